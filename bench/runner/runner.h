#pragma once
// The runner: one operation (encode, or decode to X) repeated under the chosen meters.
// Warm-up first, then repetitions until both a minimum time and a minimum count are reached.
// Every figure it returns carries its provenance.
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "codecs/codec.h"
#include "energy/counters.h"
#include "energy/energy_interval.h"
#include "energy/measurement.h"
#include "energy/rapl.h"

namespace bap::bench {

struct RunnerOptions {
  int warmup = 2;
  int min_reps = 5;
  double min_seconds = 0.05;  // per operation, summed over the timed repetitions
  int max_reps = 1'000'000;
  bool counters = true;
  std::vector<std::string> events = default_counter_events();
  bool rapl = true;
  std::optional<RaplSource> rapl_force;
  double rapl_min_seconds = 0.2;  // RAPL updates every ~1 ms: repeat the work for at least this long
  bool rapl_idle = true;          // and idle as long, to subtract idle power
};

struct Stat {
  double median = 0, min = 0, max = 0;
  static Stat of(std::vector<double> v);
};

struct CounterFigure {
  std::string event;  // as asked: "cycles"
  std::string unit;
  std::optional<Stat> per_call;  // empty when unavailable
  Provenance provenance;
  double running_fraction = 0;
};

struct OpMeasurement {
  std::string label;
  std::size_t reps = 0;
  std::size_t frames_per_call = 0, values_per_call = 0;
  Stat wall_ns;              // per call, steady_clock
  std::optional<Stat> tsc;   // per call, reference cycles
  double tsc_hz = 0;
  std::vector<CounterFigure> counters;
  std::optional<EnergyInterval> energy;  // RAPL, when a reader is present
  std::string energy_unavailable;        // why not, otherwise

  const CounterFigure* counter(const std::string& event) const;
  // Cycles per frame: perf `cycles` where measured, else TSC reference cycles, labelled as such.
  Measurement cycles_per_frame() const;
  Measurement instructions_per_frame() const;
  Measurement wall_ns_per_frame() const;
  // Net package energy per frame from RAPL, or unavailable with the reason.
  Measurement rapl_energy_per_frame_J() const;
};

class Runner {
 public:
  explicit Runner(RunnerOptions options = {});
  ~Runner();
  const RunnerOptions& options() const { return options_; }

  // Runs `op` (which handles `frames` frames of `values` values) and measures it.
  OpMeasurement run(const std::string& label, const std::function<void()>& op, std::size_t frames,
                    std::size_t values);

  // What the meters are: available or not, and why (for machine.json).
  const std::vector<CounterEvent>& counter_events() const;
  std::string rapl_status() const;
  bool rapl_available() const { return rapl_reader_ != nullptr; }

 private:
  RunnerOptions options_;
  std::unique_ptr<CounterGroup> counters_;
  std::unique_ptr<RaplReader> rapl_reader_;
  std::string rapl_why_;
};

// Decodes `bytes` into `out` (preallocated n × m) under the runner, and checks the output of the
// measured calls equals `reference` bit for bit, so the work can be neither skipped nor wrong.
// Throws std::runtime_error when it differs.
OpMeasurement measure_decode(Runner& runner, const std::string& label, const Codec& codec,
                             std::span<const std::byte> bytes, const MotionMatrix& reference, MotionMatrix& out);

}  // namespace bap::bench
