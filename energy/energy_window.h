#pragma once
// Whole-machine energy over long windows (hwmon sensors, the battery fuel gauge). These meters see the
// whole machine and update slowly, so the work is repeated for a whole window, an idle window of the same
// length is measured after it, and the pair is repeated (work, idle, work, idle: interleaved, so drift
// in the machine's background load hits both alike). Each window's energy comes with a bound on its error.
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "energy/measurement.h"

namespace bap {

// One window's figure: the energy the meter saw over [begin, end], and the bound on its error.
struct WindowReading {
  std::optional<double> energy_J;  // empty when the reading cannot give one (did not move, failed), with why
  double uncertainty_J = 0;        // |error| ≤ this, from the meter's resolution (step size, update period)
  std::string why;                 // set when energy_J is empty
  std::string detail;              // how it was obtained: "412 steps of 0.0036 J seen over 59.1 s"
};

// A meter read over windows: begin() at the start of a window, end() at its end.
class WindowMeter {
 public:
  virtual ~WindowMeter() = default;
  virtual std::string name() const = 0;    // "hwmon", "battery"
  virtual std::string source() const = 0;  // the Provenance detail: "battery:BAT0 energy_now (µWh)"
  virtual void begin() = 0;
  virtual WindowReading end() = 0;
};

struct WindowOptions {
  std::chrono::nanoseconds window = std::chrono::seconds(60);  // --energy-window
  int pairs = 2;                                                // work/idle pairs, interleaved
  std::uint64_t max_repetitions = 1'000'000'000;
  // Waits out an idle window; default std::this_thread::sleep_for. Tests inject their own.
  std::function<void(std::chrono::nanoseconds)> idle_wait;
};

struct WindowPair {
  double work_s = 0, idle_s = 0;
  std::uint64_t repetitions = 0, frames = 0;
  double work_cpu_s = 0, idle_cpu_s = 0;  // this process's CPU time in each window (CLOCK_PROCESS_CPUTIME_ID)
  WindowReading work, idle;
};

struct WindowEnergy {
  std::string meter, source;
  std::vector<WindowPair> pairs;
  // Over the pairs whose two windows both gave a figure: mean powers, and the net energy per frame
  // (work power − idle power) × work time / frames, with the bound on its error (the windows' bounds carried
  // through linearly: a worst case, not a standard deviation).
  std::optional<double> work_power_W, idle_power_W, net_per_frame_J, uncertainty_per_frame_J;
  std::optional<double> spread_per_frame_J;  // max − min of the pairs' figures (one pair: empty)
  std::size_t pairs_used = 0;
  // This process's CPU time per frame, work window minus idle window scaled to its length, over the same
  // pairs: what the energy was spent on, by a clock independent of the meter.
  std::optional<double> process_cpu_s_per_frame;
  std::string why_unavailable;  // set when net_per_frame_J is empty

  // "energy_per_frame" [J] measured by source (with the method and the bound in the detail), or unavailable.
  Measurement per_frame() const;
  // "energy_per_frame_uncertainty" [J]: the ± bound of per_frame().
  Measurement uncertainty() const;
};

// Runs `work` (which decodes `frames_per_call` frames) for a whole window, then idles a window of the same
// length, `pairs` times, reading every meter over each window (all of them over the same windows).
std::vector<WindowEnergy> measure_window_energy(const std::vector<WindowMeter*>& meters, const std::function<void()>& work,
                                                std::uint64_t frames_per_call, const WindowOptions& options = {});
// This process's CPU time, s.
double process_cpu_seconds();

}  // namespace bap
