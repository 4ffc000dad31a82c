// The energy-interval helper on a powercap fixture that the "work" and the "idle" advance.
#include <catch2/catch.hpp>

#include <fstream>
#include <thread>

#include "base/error.h"
#include "energy/energy_interval.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;

namespace {
struct FakePackage {
  std::filesystem::path file;
  std::uint64_t uj;
  void add(std::uint64_t delta) {
    uj += delta;
    test::write_text(file, std::to_string(uj));
  }
};
}  // namespace

TEST_CASE("Energy interval: repeats to the minimum, subtracts idle, divides by frames", "[rapl][interval]") {
  auto root = test::energy_fixture_copy("powercap-missing-domain", "energy-interval");
  FakePackage pkg{test::powercap_zone(root, "intel-rapl:0") / "energy_uj", 1000000};
  auto open = open_powercap_reader(root);
  REQUIRE(open.reader);

  EnergyIntervalOptions opt;
  opt.min_interval = std::chrono::milliseconds(30);
  // Idle draws 2 W: the fixture gains 2 µJ per µs of idle.
  opt.idle_wait = [&](std::chrono::nanoseconds span) {
    std::this_thread::sleep_for(span);
    pkg.add(static_cast<std::uint64_t>(span.count() / 1000 * 2));
  };
  std::uint64_t calls = 0;
  // Each call "decodes" 136 frames and costs 5000 µJ.
  auto work = [&] {
    ++calls;
    pkg.add(5000);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  EnergyInterval r = measure_energy_interval(*open.reader, work, 136, opt);
  CHECK(r.repetitions == calls);
  CHECK(r.repetitions >= 2);
  CHECK(r.frames == r.repetitions * 136);
  CHECK(r.work_s >= 0.030);
  CHECK(r.idle_s >= r.work_s);
  REQUIRE(r.domains.size() == 1);
  const DomainEnergy& d = r.domains[0];
  CHECK(d.domain == "package-0");
  REQUIRE(d.gross_J);
  CHECK(*d.gross_J == Approx(5000e-6 * static_cast<double>(r.repetitions)));
  CHECK(*d.gross_per_frame_J == Approx(*d.gross_J / static_cast<double>(r.frames)));
  REQUIRE(d.idle_power_W);
  // 2 W over the requested span, measured over a slightly longer one.
  CHECK(*d.idle_power_W <= 2.0 + 1e-9);
  CHECK(*d.idle_power_W > 1.0);
  CHECK(*d.net_J == Approx(*d.gross_J - *d.idle_power_W * r.work_s));
  CHECK(*d.net_per_frame_J == Approx(*d.net_J / static_cast<double>(r.frames)));

  auto ms = r.measurements();
  REQUIRE(ms.size() == 5);
  CHECK(ms[0].name == "energy_package-0_gross");
  CHECK(ms[1].name == "energy_package-0_net");
  CHECK(ms[2].name == "energy_package-0_gross_per_frame");
  CHECK(ms[3].name == "energy_package-0_net_per_frame");
  CHECK(ms[4].name == "idle_power_package-0");
  CHECK(ms[4].unit == "W");
  for (const auto& m : ms) {
    CHECK(m.provenance.kind == Provenance::Kind::measured);
    CHECK_THAT(m.provenance.detail, Catch::StartsWith("rapl:powercap:intel-rapl:0 (package-0)"));
  }
}

TEST_CASE("Energy interval without idle gives gross only — net says why not", "[rapl][interval]") {
  auto root = test::energy_fixture_copy("powercap-missing-domain", "energy-interval-noidle");
  FakePackage pkg{test::powercap_zone(root, "intel-rapl:0") / "energy_uj", 1000000};
  auto open = open_powercap_reader(root);
  REQUIRE(open.reader);
  EnergyIntervalOptions opt;
  opt.min_interval = std::chrono::milliseconds(5);
  opt.measure_idle = false;
  auto r = measure_energy_interval(*open.reader, [&] { pkg.add(100); }, 1, opt);
  REQUIRE(r.domains[0].gross_J);
  CHECK(*r.domains[0].gross_J == Approx(100e-6 * static_cast<double>(r.repetitions)));
  CHECK_FALSE(r.domains[0].net_J);
  auto ms = r.measurements();
  CHECK_FALSE(ms[1].value);
  CHECK_THAT(ms[1].provenance.detail, Catch::Contains("idle was not measured"));

  CHECK_THROWS_AS(measure_energy_interval(*open.reader, {}, 1, opt), UsageError);
}

TEST_CASE("Energy interval warns when net energy drowns in idle noise", "[rapl][interval]") {
  auto root = test::energy_fixture_copy("powercap-missing-domain", "energy-interval-noise");
  FakePackage pkg{test::powercap_zone(root, "intel-rapl:0") / "energy_uj", 1000000};
  auto open = open_powercap_reader(root);
  REQUIRE(open.reader);
  EnergyIntervalOptions opt;
  opt.min_interval = std::chrono::milliseconds(5);
  opt.idle_wait = [&](std::chrono::nanoseconds span) {
    std::this_thread::sleep_for(span);
    pkg.add(1000000);  // idle burns far more than the work
  };
  auto r = measure_energy_interval(*open.reader, [&] { pkg.add(1); }, 1, opt);
  REQUIRE(r.domains[0].net_J);
  CHECK(*r.domains[0].net_J < 0);
  REQUIRE_FALSE(r.warnings.empty());
  CHECK_THAT(r.warnings.back(), Catch::Contains("negative"));
}
