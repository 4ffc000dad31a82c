#pragma once
// Clocks that always work: steady_clock, and a constant-rate counter as a source of *reference* ticks:
// the TSC on x86-64, the ARM generic timer (cntvct_el0, at cntfrq_el0 Hz) on aarch64. Both tick at
// a constant rate regardless of the core's frequency, so neither is ever reported as core cycles.
// The API keeps the TSC's names (tsc_*, the "tsc" meter and column ids); provenance strings name
// the counter that ran (reference_counter_label()).
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "energy/measurement.h"

namespace bap {

inline std::uint64_t steady_now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

// CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID), ns: the fallback CPU-time meter where
// perf's task-clock cannot be opened. Time the thread spends descheduled does not count.
std::uint64_t thread_cpu_now_ns();

// True on x86-64 builds (rdtsc/rdtscp) and aarch64 builds (cntvct_el0).
bool tsc_supported();
// "tsc" on x86-64, "arm generic timer cntvct_el0" on aarch64: how provenance strings name the counter.
const char* reference_counter_label();
bool tsc_is_x86();  // the counter is the x86 TSC (not the ARM generic timer)
// x86-64: rdtsc, preceded by lfence so earlier instructions retire first (start of an interval).
// aarch64: isb, then cntvct_el0.
std::uint64_t read_tsc_start();
// x86-64: rdtscp then lfence: waits for earlier instructions, and keeps later ones from starting
// early (end of an interval). aarch64: isb, cntvct_el0, isb.
std::uint64_t read_tsc_end();
// aarch64: cntfrq_el0, the generic timer's frequency as firmware set it (0 elsewhere).
std::uint64_t generic_timer_frequency();

struct TscCalibration {
  bool available = false;
  double hz = 0;                 // ticks per second: measured against steady_clock (TSC), cntfrq_el0 (ARM)
  double calibration_ms = 0;     // the span it was measured (ARM: checked) over
  double measured_hz = 0;        // ARM: the rate measured against steady_clock, beside cntfrq_el0's
  std::string why_unavailable;   // set when !available
  std::string label() const;     // "tsc reference cycles @ 2.096 GHz (calibrated vs steady_clock over 50 ms)"
};

// Measured once per process (the first call takes `span`, later calls return the cached value).
const TscCalibration& tsc_calibration();
// Measures afresh; exposed for tests and for `bapbench meters`.
TscCalibration calibrate_tsc(std::chrono::milliseconds span = std::chrono::milliseconds(50));

// Meter: wall time (steady_clock, ns) and TSC reference cycles for the interval.
class ClockMeter final : public Meter {
 public:
  std::string name() const override { return "clock"; }
  void start() override {
    t0_ns_ = steady_now_ns();
    tsc0_ = tsc_supported() ? read_tsc_start() : 0;
  }
  void stop() override {
    tsc1_ = tsc_supported() ? read_tsc_end() : 0;
    t1_ns_ = steady_now_ns();
  }
  // "wall_time" [ns] measured:clock:steady_clock, "tsc_reference_cycles" [reference cycles] measured:tsc
  // (measured:arm generic timer cntvct_el0 on aarch64).
  std::vector<Measurement> read() const override;
  std::uint64_t elapsed_ns() const { return t1_ns_ - t0_ns_; }
  std::uint64_t elapsed_tsc() const { return tsc1_ - tsc0_; }

 private:
  std::uint64_t t0_ns_ = 0, t1_ns_ = 0, tsc0_ = 0, tsc1_ = 0;
};

}  // namespace bap
