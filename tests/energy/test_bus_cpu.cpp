// Bus model (sec. 5.3) and the CPU cycles × J/cycle model.
#include <catch2/catch.hpp>

#include <limits>

#include "base/error.h"
#include "energy/bus_model.h"
#include "energy/clock.h"
#include "energy/cpu_model.h"
#include "energy/profiles.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;

TEST_CASE("Bus byte counts for a known stream", "[bus]") {
  // A BAP stream of the paper's minimum size for n = 136, m = 62 (9,642 bytes), of which the lookup
  // tables are 2 segments × 2^8 floats = 2048 bytes, decoded into 136·62 floats.
  DecodeTraffic t;
  t.stream_bytes_read = 9642 - 2048;
  t.table_bytes_read = 136 * 58 * 4;  // one 4-byte table entry read per indexed value (m − FDF = 58 columns)
  t.state_bytes_read = 0;
  t.output_bytes_written = 136 * 62 * 4;
  BusBytes b = bus_bytes(9642, t, 136 * 62);
  CHECK(b.mw == 9642);
  CHECK(b.mg == 33728);
  CHECK(b.cm == 7594 + 31552 + 33728);

  BusProfile p = load_bus_profile(find_energy_profile("bus", "horowitz-2014-dram"));
  REQUIRE(p.mw_pJ_per_byte == 162.5);
  BusEnergy e = bus_energy(b, p);
  CHECK(e.mw_mJ == Approx(9642 * 162.5e-9));
  CHECK(e.mg_mJ == Approx(33728 * 162.5e-9));
  CHECK(e.cm_mJ == Approx(72874 * 162.5e-9));
  CHECK(e.total_mJ == Approx(e.mw_mJ + e.cm_mJ + e.mg_mJ));
  auto ms = e.measurements();
  REQUIRE(ms.size() == 4);
  for (const auto& m : ms) {
    CHECK(m.provenance.kind == Provenance::Kind::modeled);
    CHECK_THAT(m.provenance.detail, Catch::Contains("BUS_mw=9642B") && Catch::Contains("BUS_mg=33728B") &&
                                        Catch::Contains("profile=horowitz-2014-dram"));
  }
}

TEST_CASE("Bus byte counts refuse to overflow", "[bus]") {
  DecodeTraffic t;
  t.stream_bytes_read = std::numeric_limits<std::uint64_t>::max();
  t.output_bytes_written = 1;
  CHECK_THROWS_AS(bus_bytes(1, t, 1), UsageError);
  CHECK_THROWS_AS(bus_bytes(1, {}, std::numeric_limits<std::uint64_t>::max() / 2), UsageError);
}

TEST_CASE("CPU model: cycles × J/cycle from a TDP-derived profile", "[cpu-model]") {
  CpuProfile p = load_cpu_profile(find_energy_profile("cpu", "amd-epyc-9654-tdp"));
  // 360 W / (96 × 2.4 GHz) = 1.5625 nJ per cycle.
  CHECK(p.nJ_per_cycle == Approx(1.5625));
  Measurement core = cpu_energy(p, 2e9, CycleKind::core, "perf:cycles");
  CHECK(*core.value == Approx(3.125));
  CHECK(core.unit == "J");
  CHECK(core.provenance.kind == Provenance::Kind::modeled);
  CHECK_THAT(core.provenance.detail, Catch::Contains("core cycles") && Catch::Contains("perf:cycles"));

  Measurement ref = cpu_energy(p, 2e9, CycleKind::tsc_reference, "tsc");
  CHECK(*ref.value == Approx(3.125));
  // The reference counter by name: the TSC on x86-64, the ARM generic timer on aarch64.
  CHECK_THAT(ref.provenance.detail, Catch::Contains(tsc_is_x86() ? "TSC reference cycles"
                                                                 : "arm generic timer cntvct_el0 reference ticks"));

  Measurement none = cpu_energy(p, std::nullopt, CycleKind::core, "perf:cycles");
  CHECK_FALSE(none.value);
  CHECK(none.provenance.kind == Provenance::Kind::unavailable);

  CHECK_THROWS_AS(cpu_profile_from_tdp("x", 0, 4, 1e9), UsageError);
  auto dir = test::scratch_dir("energy-cpu-bad");
  test::write_text(dir / "c.json", R"({"kind":"cpu","name":"x","tdp_W":100,"cores":2.5,"base_hz":1e9})");
  CHECK_THROWS_AS(load_cpu_profile(dir / "c.json"), InputError);
}
