// steady_clock and TSC reference cycles (the ARM generic timer's ticks on aarch64).
#include <catch2/catch.hpp>

#include <thread>

#include "energy/clock.h"

using namespace bap;

TEST_CASE("TSC is calibrated against steady_clock and labelled as reference cycles", "[clock]") {
  if (!tsc_supported()) {
    WARN("not an x86-64 or aarch64 build: no TSC, no generic timer");
    return;
  }
  const TscCalibration& c = tsc_calibration();
  REQUIRE(c.available);
  if (tsc_is_x86()) {
    CHECK(c.hz > 1e8);
  } else {
    // cntfrq_el0: 1 MHz .. 1 GHz in practice (ARMv8.6 fixes 1 GHz; qemu 62.5 MHz); the rate measured
    // against steady_clock must agree with it, or the register was read wrong.
    CHECK(c.hz == static_cast<double>(generic_timer_frequency()));
    CHECK(c.hz >= 1e6);
    CHECK(c.measured_hz == Approx(c.hz).epsilon(0.05));
    CHECK_THAT(c.label(), Catch::StartsWith("arm generic timer cntvct_el0") && Catch::Contains("cntfrq_el0"));
  }
  CHECK(c.hz < 1e10);
  CHECK(c.calibration_ms >= 50);
  CHECK_THAT(c.label(), Catch::Contains(tsc_is_x86() ? "reference cycles" : "reference ticks") &&
                           Catch::Contains("not core cycles"));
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
  CHECK_THAT(r[1].provenance.detail, Catch::StartsWith(reference_counter_label()) && Catch::Contains("not core cycles"));
  // The two clocks measure the same interval: ticks / rate ≈ wall time.
  double tsc_ns = *r[1].value / tsc_calibration().hz * 1e9;
  CHECK(tsc_ns == Approx(*r[0].value).epsilon(0.1));
}
