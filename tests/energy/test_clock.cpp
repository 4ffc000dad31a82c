// steady_clock and TSC reference cycles.
#include <catch2/catch.hpp>

#include <thread>

#include "energy/clock.h"

using namespace bap;

TEST_CASE("TSC is calibrated against steady_clock and labelled as reference cycles", "[clock]") {
  if (!tsc_supported()) {
    WARN("not an x86 build: no TSC");
    return;
  }
  const TscCalibration& c = tsc_calibration();
  REQUIRE(c.available);
  CHECK(c.hz > 1e8);
  CHECK(c.hz < 1e10);
  CHECK(c.calibration_ms >= 50);
  CHECK_THAT(c.label(), Catch::Contains("reference cycles") && Catch::Contains("not core cycles"));
  CHECK(&tsc_calibration() == &c);  // measured once

  std::uint64_t a = read_tsc_start(), b = read_tsc_end();
  CHECK(b >= a);
}

TEST_CASE("ClockMeter gives wall time and TSC reference cycles that agree", "[clock]") {
  ClockMeter m;
  m.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  m.stop();
  auto r = m.read();
  REQUIRE(r.size() == 2);
  CHECK(r[0].name == "wall_time");
  CHECK(r[0].unit == "ns");
  CHECK(*r[0].value >= 100e6);
  CHECK(r[0].provenance.label() == "measured:clock:steady_clock");
  if (!tsc_supported()) return;
  CHECK(r[1].name == "tsc_reference_cycles");
  CHECK(r[1].unit == "reference cycles");
  CHECK_THAT(r[1].provenance.detail, Catch::StartsWith("tsc") && Catch::Contains("not core cycles"));
  // The two clocks measure the same interval: ticks / rate ≈ wall time.
  double tsc_ns = *r[1].value / tsc_calibration().hz * 1e9;
  CHECK(tsc_ns == Approx(*r[0].value).epsilon(0.1));
}
