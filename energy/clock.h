#pragma once
// Clocks that always work: steady_clock, and the TSC as a source of *reference* cycles.
// The TSC ticks at a constant rate regardless of the core's frequency, so it is never reported as core cycles.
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

// True on x86-64 builds, where rdtsc/rdtscp exist.
bool tsc_supported();
// rdtsc, preceded by lfence so earlier instructions retire first (start of an interval).
std::uint64_t read_tsc_start();
// rdtscp then lfence: waits for earlier instructions, and keeps later ones from starting early (end of an interval).
std::uint64_t read_tsc_end();

struct TscCalibration {
  bool available = false;
  double hz = 0;                 // TSC ticks per second, measured against steady_clock
  double calibration_ms = 0;     // the span it was measured over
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
  // "wall_time" [ns] measured:clock:steady_clock, "tsc_reference_cycles" [reference cycles] measured:tsc.
  std::vector<Measurement> read() const override;
  std::uint64_t elapsed_ns() const { return t1_ns_ - t0_ns_; }
  std::uint64_t elapsed_tsc() const { return tsc1_ - tsc0_; }

 private:
  std::uint64_t t0_ns_ = 0, t1_ns_ = 0, tsc0_ = 0, tsc1_ = 0;
};

}  // namespace bap
