#pragma once
// The runner: operations measured together, their repetitions interleaved (A B C A B C …) so that
// drift hits all of them alike. Per operation: calibration (enough calls per repetition to outlast
// the meters' resolution), warm-up until stable, then timed repetitions until the median's 95 %
// confidence half-width is within `target_ci` of the median, or a per-operation time cap. The timed
// thread is pinned to one CPU. Every repetition's sample is kept, per frame, for every meter.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "reports/study.h"

#include "codecs/codec.h"
#include "energy/counters.h"
#include "energy/energy_interval.h"
#include "energy/energy_window.h"
#include "energy/machine_state.h"
#include "energy/measurement.h"
#include "energy/rapl.h"

namespace bap::bench {

struct RunnerOptions {
  int min_reps = 6;           // timed repetitions, at least (6: the fewest with a 95 % interval for the median)
  double min_seconds = 0.05;  // per operation, summed over the timed repetitions, at least
  double max_seconds = 0.5;   // per operation: the cap when the CI rule is not met (timed repetitions only)
  int max_reps = 100000;
  double target_ci = 0.01;    // stop once the median's 95 % half-width ≤ this × the median
  double rep_seconds = 0.0005;  // a repetition runs the operation enough times to last about this long
  // Warm-up: until the median of the last warmup_k samples moves by < warmup_tolerance, at least
  // warmup_min and at most warmup_max_reps samples or warmup_max_seconds.
  int warmup_k = 3;
  double warmup_tolerance = 0.02;
  int warmup_min = 2;
  int warmup_max_reps = 30;
  double warmup_max_seconds = 0.1;
  int pin_cpu = -1;           // the CPU the timed thread runs on: -1 the one it is on, -2 none
  bool counters = true;
  std::vector<std::string> events = default_counter_events();
  bool rapl = true;
  std::optional<RaplSource> rapl_force;
  double rapl_min_seconds = 0.2;  // RAPL updates every ~1 ms: repeat the work for at least this long
  bool rapl_idle = true;          // and idle as long, to subtract idle power
  std::uint64_t rapl_max_repetitions = 1'000'000'000;  // cap on the RAPL interval's repetitions (warns when hit)
  std::filesystem::path rapl_root = "/";               // where /sys and /dev are (tests: fixture trees)
  std::function<void(std::chrono::nanoseconds)> rapl_idle_wait;  // tests: drive a fixture while "idle"
  // Whole-machine meters (--meters hwmon,battery): read over interleaved work/idle windows of
  // energy_window_s each, energy_window_pairs times per operation, in the energy round.
  bool hwmon = false, battery = false;
  std::filesystem::path sysfs_root = "/sys";  // --sysfs-root
  double energy_window_s = 60;
  int energy_window_pairs = 2;
  std::filesystem::path state_root = "/";  // where /proc and /sys are for the machine state (tests: fixtures)
};

struct CounterFigure {
  std::string event;  // as asked: "cycles"
  std::string unit;
  std::vector<double> per_frame;  // per repetition; empty when unavailable
  Provenance provenance;
  double running_fraction_min = 0;  // over the repetitions (multiplexing)
};

struct OpMeasurement {
  std::string label;
  std::size_t reps = 0, calls_per_rep = 1, warmup_reps = 0;
  bool warmed = false;       // the warm-up rule was met (else it stopped at its cap)
  std::string stop;          // "ci" (target met), "time cap", "rep cap"
  std::size_t frames_per_call = 0, values_per_call = 0;
  double timed_seconds = 0;  // wall time of the timed repetitions
  report::SampleSeries wall, cpu;         // always
  std::optional<report::SampleSeries> tsc;
  double tsc_hz = 0;
  std::vector<CounterFigure> counters;
  std::optional<EnergyInterval> energy;  // RAPL, when a reader is present
  std::string energy_unavailable;        // why not, otherwise
  std::optional<WindowEnergy> hwmon_energy, battery_energy;  // whole-machine windows, when requested and present
  std::string hwmon_unavailable, battery_unavailable;        // why not, otherwise
  int cpu_pinned = -1;
  std::vector<int> rounds;  // per repetition: the round it was timed in (1, 2, ...; append_round)
  // Per repetition: the machine over its round's timed repetitions (steal, load, running processes,
  // frequency) and the timed thread's switches over the repetition itself, outside the clocks' bracket.
  std::vector<MachineState> state;

  const CounterFigure* counter(const std::string& event) const;
  // The headline: perf `cycles` where measured in every repetition, else CPU time in ns.
  report::SampleSeries cost() const;
  std::optional<report::SampleSeries> cycles() const;        // perf cycles, when measured
  std::optional<report::SampleSeries> instructions() const;  // perf instructions, when measured
  // Medians per frame, with provenance.
  Measurement cost_per_frame() const;
  Measurement cycles_per_frame() const;        // perf cycles only; unavailable otherwise, with why
  Measurement instructions_per_frame() const;
  Measurement cpu_ns_per_frame() const;
  Measurement wall_ns_per_frame() const;
  Measurement tsc_ticks_per_frame() const;     // the TSC, a labelled extra
  // Net package energy per frame from RAPL, or unavailable with the reason; every interval warning
  // is part of its provenance.
  Measurement rapl_energy_per_frame_J() const;
  // The whole-machine meters' net energy per frame and its ± bound, or unavailable with why.
  Measurement hwmon_energy_per_frame_J() const;
  Measurement battery_energy_per_frame_J() const;
  // Every sample series, for samples.csv (prefix "decode_" already in the names).
  std::vector<report::SampleSeries> all_samples() const;
};

// One operation of an interleaved group: `op` handles `frames` frames of `values` values.
struct Candidate {
  std::string label;
  std::function<void()> op;
  std::size_t frames = 0, values = 0;
  bool window_energy = true;  // read the whole-machine meters over windows of it (not for the speed probe)
};

struct GroupMeasurement {
  std::vector<OpMeasurement> ops;
  int cpu = -1;                     // where the timed thread was pinned; -1 when not
  std::string pinning;              // "pinned to CPU 1" or why not
  double load_before = -1, load_after = -1;  // 1-minute load average; -1 when unreadable
  MachineState state;               // over the timed repetitions (warm-up and calibration left out)
  double seconds = 0;               // wall time of the whole group, warm-up and calibration included
};

// What one call of run_interleaved may override: a round of several takes a share of the repetitions.
struct RoundOptions {
  std::optional<int> min_reps;
  std::optional<double> min_seconds, max_seconds;
  bool energy = true;  // read RAPL (when a reader is present) after the timed repetitions
};

class Runner {
 public:
  explicit Runner(RunnerOptions options = {});
  ~Runner();
  const RunnerOptions& options() const { return options_; }

  // Measures the operations together, repetitions interleaved.
  GroupMeasurement run_interleaved(const std::vector<Candidate>& ops, const RoundOptions& round = {});
  // One operation alone.
  OpMeasurement run(const std::string& label, const std::function<void()>& op, std::size_t frames,
                    std::size_t values);

  // What the meters are: available or not, and why (for machine.json).
  const std::vector<CounterEvent>& counter_events() const;
  std::string cpu_time_meter() const;  // "task-clock" or "thread-cputime"
  std::string rapl_status() const;
  bool rapl_available() const { return rapl_reader_ != nullptr; }
  // "available: <source>" or why not, per whole-machine meter.
  std::string hwmon_status() const;
  std::string battery_status() const;

 private:
  RunnerOptions options_;
  std::unique_ptr<CounterGroup> counters_;
  std::unique_ptr<RaplReader> rapl_reader_;
  std::string rapl_why_;
  std::unique_ptr<WindowMeter> hwmon_, battery_;
  std::string hwmon_why_ = "hwmon not requested (--meters)", battery_why_ = "battery not requested (--meters)";
  int task_clock_ = -1;  // index of perf::TASK-CLOCK among the events, when opened
};

// The stopping rule after each timed repetition of one operation: "ci" once it has min_reps,
// min_seconds and a median 95 % half-width ≤ target_ci of the median; "time cap" once its timed
// seconds reach max_seconds (with min_reps); "rep cap" at max_reps; "" to go on.
std::string stop_rule(std::span<const double> headline, double timed_seconds, const RunnerOptions& o);

// The 1-minute load average, or -1.
double load_average_1min();
// The machine counts as busy when the 1-minute load average, less the one thread the benchmark
// itself keeps runnable, exceeds 0.5 per online CPU.
bool machine_busy(double load, int cpus);

// One decode of an interleaved group: `bytes` decoded into `out` (preallocated like `reference`).
struct DecodeJob {
  std::string label;
  const Codec* codec = nullptr;
  std::span<const std::byte> bytes;
  const MotionMatrix* reference = nullptr;
  MotionMatrix* out = nullptr;
};

// Decodes every job under the runner, interleaved, and checks each output equals its reference bit
// for bit afterwards, so the work can be neither skipped nor wrong. Throws std::runtime_error when it differs.
// `extra` (the speed probe) joins the group after the decodes: g.ops holds the decodes, then them.
GroupMeasurement measure_decodes(Runner& runner, const std::vector<DecodeJob>& jobs,
                                 const std::vector<Candidate>& extra = {}, const RoundOptions& round = {});

// Pools a later round's measurement of the same operation into `into`: samples appended, repetitions
// and times summed, the smallest running fraction kept; `stop` lists each round's reason when they differ.
// A meter missing from either round is left out of the pool, with why. Energy stays the first round's.
void append_round(OpMeasurement& into, OpMeasurement&& round);

// One decode alone (same checks).
OpMeasurement measure_decode(Runner& runner, const std::string& label, const Codec& codec,
                             std::span<const std::byte> bytes, const MotionMatrix& reference, MotionMatrix& out);

}  // namespace bap::bench
