// RAPL through the perf power PMU (fixture sysfs, scripted counters) and MSRs (recorded register values).
#include <catch2/catch.hpp>

#include <map>

#include "base/error.h"
#include "energy/rapl.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;

namespace {
// Counters that advance by a fixed step per read, like a package burning constant power.
class SteppingCounter final : public RawCounter {
 public:
  SteppingCounter(std::uint64_t start, std::uint64_t step) : next_(start), step_(step) {}
  std::optional<std::uint64_t> read() const override {
    auto v = next_;
    next_ += step_;
    return v;
  }

 private:
  mutable std::uint64_t next_, step_;
};
}  // namespace

TEST_CASE("perf power PMU: type, cpumask, events, scale and unit from sysfs", "[rapl][perf]") {
  std::string why;
  auto pmu = parse_perf_power_pmu(test::energy_fixture("perf-power"), why);
  REQUIRE(pmu);
  CHECK(pmu->type == 23);
  CHECK(pmu->cpus == std::vector<int>{0, 4});
  REQUIRE(pmu->events.size() == 4);
  CHECK(pmu->events[0].event == "energy-cores");
  CHECK(pmu->events[0].config == 0x01);
  CHECK(pmu->events[1].event == "energy-pkg");
  CHECK(pmu->events[1].config == 0x02);
  CHECK(pmu->events[1].scale == Approx(1.0 / 4294967296.0));  // 2^-32 J
  CHECK(pmu->events[1].unit == "Joules");
  REQUIRE(pmu->skipped.size() == 1);
  CHECK(pmu->skipped[0].first == "energy-gpu");
  CHECK_THAT(pmu->skipped[0].second, Catch::Contains(".scale missing"));

  CHECK_FALSE(parse_perf_power_pmu(test::energy_fixture("powercap-intel"), why));
  CHECK_THAT(why, Catch::Contains("devices/power absent"));
}

TEST_CASE("perf power PMU: readings are counts × scale per package", "[rapl][perf]") {
  std::map<std::string, int> opened;
  PerfPowerOpener opener = [&](std::uint32_t type, const PerfPowerEvent& ev, int cpu,
                               std::string& why) -> std::unique_ptr<RawCounter> {
    REQUIRE(type == 23);
    ++opened[ev.event + "@" + std::to_string(cpu)];
    if (ev.event == "energy-ram" && cpu == 4) {
      why = "energy-ram on cpu 4: perf_event_open: ENOENT";
      return nullptr;
    }
    // 2^32 counts per read = 1 J per read.
    return std::make_unique<SteppingCounter>(cpu * 1000, std::uint64_t{1} << 32);
  };
  auto open = open_perf_power_reader(test::energy_fixture("perf-power"), opener);
  REQUIRE(open.reader);
  CHECK(open.reader->source() == RaplSource::perf);
  std::vector<std::string> names;
  for (const auto& d : open.reader->domains()) names.push_back(d.name);
  CHECK(names == std::vector<std::string>{"package-0:core", "package-0", "psys", "package-0:dram", "package-1:core",
                                          "package-1"});
  CHECK(opened.count("energy-psys@4") == 0);  // platform-wide: opened once
  open.reader->start();
  open.reader->stop();
  for (const auto& m : open.reader->read()) {
    if (m.name == "energy_package-1:dram") {
      CHECK_FALSE(m.value);
      CHECK_THAT(m.provenance.detail, Catch::Contains("ENOENT"));
    } else if (m.name == "energy_package-0:uncore") {
      CHECK_FALSE(m.value);  // the skipped energy-gpu event
    } else {
      REQUIRE(m.value);
      CHECK(*m.value == Approx(1.0));
      CHECK_THAT(m.provenance.detail, Catch::StartsWith("rapl:perf:energy-"));
    }
  }
}

TEST_CASE("perf power PMU: a fixture root is parsed but never opened without an opener", "[rapl][perf]") {
  auto open = open_perf_power_reader(test::energy_fixture("perf-power"));
  CHECK_FALSE(open.reader);
  CHECK_THAT(open.why_not, Catch::Contains("parsed") && Catch::Contains("4 events"));
  PerfPowerOpener denied = [](std::uint32_t, const PerfPowerEvent& ev, int cpu, std::string& why) {
    why = ev.event + " on cpu " + std::to_string(cpu) + ": EACCES";
    return std::unique_ptr<RawCounter>();
  };
  auto none = open_perf_power_reader(test::energy_fixture("perf-power"), denied);
  CHECK_FALSE(none.reader);
  CHECK_THAT(none.why_not, Catch::Contains("EACCES"));
}

TEST_CASE("MSR unit register decoding, Intel and AMD", "[rapl][msr]") {
  // Intel Skylake 0x606 = 0x000A0E03.
  RaplUnits intel = decode_rapl_units(0x000A0E03);
  CHECK(intel.power_bits == 3);
  CHECK(intel.energy_bits == 14);
  CHECK(intel.time_bits == 10);
  CHECK(intel.watts_per_unit == 0.125);
  CHECK(intel.joules_per_unit == Approx(61.03515625e-6));
  CHECK(intel.seconds_per_unit == Approx(1.0 / 1024));
  // AMD Zen 2 0xC0010299 = 0x000A1003.
  RaplUnits amd = decode_rapl_units(0x000A1003);
  CHECK(amd.energy_bits == 16);
  CHECK(amd.joules_per_unit == Approx(15.2587890625e-6));
  CHECK(amd.power_bits == 3);
  CHECK(amd.time_bits == 10);
  CHECK(msr_energy_count(0xABCD000000100000ull) == 0x00100000u);
}

TEST_CASE("MSR layouts per vendor and family", "[rapl][msr]") {
  std::string why;
  auto intel = rapl_msr_layout("GenuineIntel", 6, 94, 0, why);
  REQUIRE(intel);
  CHECK(intel->unit_register == 0x606);
  REQUIRE(intel->domains.size() == 4);
  CHECK(intel->domains[0].address == 0x611);
  CHECK(intel->domains[1].address == 0x639);
  CHECK(intel->domains[2].address == 0x641);
  CHECK(intel->domains[3].address == 0x619);
  CHECK(intel->domains[3].fixed_joules_per_unit == 0);  // client part: DRAM uses the unit register
  auto skx = rapl_msr_layout("GenuineIntel", 6, 0x55, 0, why);  // Skylake-SP
  REQUIRE(skx);
  CHECK(skx->domains[3].fixed_joules_per_unit == Approx(15.2587890625e-6));
  auto amd = rapl_msr_layout("AuthenticAMD", 0x17, 49, 3, why);
  REQUIRE(amd);
  CHECK(amd->unit_register == 0xC0010299u);
  CHECK(amd->domains[0].address == 0xC001029Bu);
  CHECK(amd->domains[1].address == 0xC001029Au);
  CHECK(amd->domains[1].name == "cpu3:core");
  CHECK(rapl_msr_layout("AuthenticAMD", 0x1A, 2, 0, why));  // Zen 5 (family 1Ah), as on our VMs
  CHECK_FALSE(rapl_msr_layout("AuthenticAMD", 0x15, 2, 0, why));
  CHECK_THAT(why, Catch::Contains("family 0x15"));
  CHECK_FALSE(rapl_msr_layout("CentaurHauls", 6, 15, 0, why));
}

TEST_CASE("MSR reader on recorded Intel registers: 32-bit wrap, absent domains", "[rapl][msr]") {
  auto msr = RecordedMsr::load(test::energy_fixture("msr") / "intel-skylake.json");
  auto open = open_msr_reader(test::energy_fixture("msr-intel"), 0, msr);
  REQUIRE(open.reader);
  const auto& d = open.reader->domains();
  REQUIRE(d.size() == 2);
  CHECK(d[0].name == "package-0");
  CHECK(d[1].name == "package-0:core");
  CHECK(d[0].wrap_modulus == kMsrEnergyModulus);
  REQUIRE(open.reader->skipped_domains().size() == 2);  // PP1 and DRAM: EIO
  CHECK_THAT(open.reader->skipped_domains()[0].second, Catch::Contains("0x641") && Catch::Contains("EIO"));
  msr->rewind();  // opening probed each register once
  open.reader->start();
  open.reader->stop();
  auto ms = open.reader->read();
  // Package 0xFFFF0000 → 0x00010000 across the wrap: 0x20000 units × 2^-14 J = 8 J.
  CHECK(ms[0].name == "energy_package-0");
  CHECK(*ms[0].value == Approx(8.0));
  // PP0 0x12340000 → 0x12344000: 0x4000 units = 1 J.
  CHECK(*ms[1].value == Approx(1.0));
  CHECK(ms[0].provenance.detail == "rapl:msr:msr0x611@cpu0 (package-0)");
}

TEST_CASE("MSR reader on recorded AMD registers: reserved high bits masked", "[rapl][msr]") {
  auto msr = RecordedMsr::load(test::energy_fixture("msr") / "amd-zen2.json");
  RaplOptions o;
  o.root = test::energy_fixture("msr-amd");
  o.msr = msr;
  auto sel = select_rapl(o);
  REQUIRE(sel.reader);
  CHECK(sel.reader->source() == RaplSource::msr);
  msr->rewind();
  REQUIRE(sel.tried.size() == 3);
  CHECK_FALSE(sel.tried[0].available);
  CHECK_FALSE(sel.tried[1].available);
  sel.reader->start();
  sel.reader->stop();
  auto ms = sel.reader->read();
  REQUIRE(ms.size() == 2);
  // Package 0x100000 → 0x140000: 0x40000 units × 2^-16 J = 4 J; core 0x20000 → 0x28000 = 0x8000 units = 0.5 J.
  CHECK(ms[0].name == "energy_package-0");
  CHECK(*ms[0].value == Approx(4.0));
  CHECK(ms[1].name == "energy_cpu0:core");
  CHECK(*ms[1].value == Approx(0.5));
}

TEST_CASE("MSR: missing device and malformed recordings", "[rapl][msr]") {
  auto open = open_msr_reader(test::energy_fixture("msr-intel"));
  CHECK_FALSE(open.reader);
  CHECK_THAT(open.why_not, Catch::Contains("dev/cpu/0/msr absent") && Catch::Contains("modprobe msr"));
  auto dir = test::scratch_dir("energy-msr-bad");
  test::write_text(dir / "a.json", R"({"registers": {"0x606": ["zz"]}})");
  CHECK_THROWS_AS(RecordedMsr::load(dir / "a.json"), InputError);
  test::write_text(dir / "b.json", R"({"registers": {"0x606": []}})");
  CHECK_THROWS_AS(RecordedMsr::load(dir / "b.json"), InputError);
  test::write_text(dir / "c.json", R"([1,2])");
  CHECK_THROWS_AS(RecordedMsr::load(dir / "c.json"), InputError);
  test::write_text(dir / "d.json", R"({"registers": {"0x1FFFFFFFF": ["1"]}})");
  CHECK_THROWS_AS(RecordedMsr::load(dir / "d.json"), InputError);
}
