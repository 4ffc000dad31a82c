#include "bench/runner/runner.h"
#include "bench/runner/calibrate.h"

#include <fmt/format.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "energy/clock.h"
#include "energy/battery.h"
#include "energy/hwmon.h"
#include "energy/rapl_package.h"
#include "reports/stats.h"

namespace bap::bench {
namespace {

bool is_task_clock(const std::string& name) {
  std::string u = name;
  for (char& ch : u) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return u.find("TASK-CLOCK") != std::string::npos || u.find("TASK_CLOCK") != std::string::npos;
}

// Pins the calling thread to one CPU for the life of the object, then restores its mask.
class Pin {
 public:
  explicit Pin(int want) {
    if (want == -2) {
      note_ = "not pinned (pinning disabled)";
      return;
    }
    if (::sched_getaffinity(0, sizeof(saved_), &saved_) != 0) {
      note_ = fmt::format("not pinned: sched_getaffinity: {}", std::strerror(errno));
      return;
    }
    int target = want >= 0 ? want : ::sched_getcpu();
    if (target < 0 || !CPU_ISSET(target, &saved_)) {
      note_ = fmt::format("not pinned: CPU {} is not in this thread's affinity mask", target);
      return;
    }
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(target, &one);
    if (::sched_setaffinity(0, sizeof(one), &one) != 0) {
      note_ = fmt::format("not pinned: sched_setaffinity: {}", std::strerror(errno));
      return;
    }
    cpu_ = target;
    note_ = fmt::format("pinned to CPU {}", target);
  }
  ~Pin() {
    if (cpu_ >= 0) ::sched_setaffinity(0, sizeof(saved_), &saved_);
  }
  Pin(const Pin&) = delete;
  Pin& operator=(const Pin&) = delete;
  int cpu() const { return cpu_; }
  const std::string& note() const { return note_; }

 private:
  cpu_set_t saved_{};
  int cpu_ = -1;
  std::string note_;
};

struct OpState {
  const Candidate* c = nullptr;
  std::size_t calls = 1;
  std::vector<double> warm;  // CPU ns per call
  double warm_s = 0;
  bool warm_done = false, warmed = false;
  std::vector<double> wall, cpu_thread, cpu_task, tsc;  // per frame
  std::vector<MachineState> switches;                   // per repetition: the thread's switches only
  std::vector<std::vector<double>> ev;                   // per event, per frame
  std::vector<double> running_min;
  std::vector<bool> ev_complete;                         // a value in every repetition
  bool task_complete = true;
  double timed_s = 0;
  bool done = false;
  std::string stop;
  double per_frame(double v) const {
    const double d = static_cast<double>(calls) * static_cast<double>(std::max<std::size_t>(1, c->frames));
    return v / d;
  }
};

}  // namespace

std::size_t calls_for(const std::function<void()>& op, double rep_seconds) {
  double call_s = 1e-9;
  for (std::size_t batch = 1;; batch *= 2) {
    double batch_s = std::numeric_limits<double>::infinity();
    for (int twice = 0; twice < 2; ++twice) {
      const std::uint64_t c0 = thread_cpu_now_ns();
      for (std::size_t k = 0; k < batch; ++k) op();
      batch_s = std::min(batch_s, static_cast<double>(thread_cpu_now_ns() - c0) * 1e-9);
    }
    call_s = std::max(1e-9, batch_s / static_cast<double>(batch));
    if (batch_s >= rep_seconds / 8 || batch >= 65536) break;
  }
  return static_cast<std::size_t>(std::clamp(std::ceil(rep_seconds / call_s), 1.0, 65536.0));
}

std::string stop_rule(std::span<const double> headline, double timed_seconds, const RunnerOptions& o) {
  const auto n = static_cast<long long>(headline.size());
  const bool enough = n >= o.min_reps && timed_seconds >= o.min_seconds;
  if (enough && stats::median_converged(headline, o.target_ci)) return "ci";
  if (timed_seconds >= o.max_seconds && n >= o.min_reps) return "time cap";
  if (n >= o.max_reps) return "rep cap";
  return "";
}

double load_average_1min() {
  double l[1];
  return ::getloadavg(l, 1) == 1 ? l[0] : -1;
}

bool machine_busy(double load, int cpus) {
  if (load < 0 || cpus <= 0) return false;
  return (load - 1.0) / static_cast<double>(cpus) > 0.5;
}

Runner::Runner(RunnerOptions options) : options_(std::move(options)) {
  if (options_.counters && !options_.events.empty()) {
    counters_ = std::make_unique<CounterGroup>(options_.events);
    for (std::size_t e = 0; e < counters_->events().size(); ++e)
      if (counters_->events()[e].opened && is_task_clock(counters_->events()[e].name)) task_clock_ = static_cast<int>(e);
  }
  if (options_.rapl) {
    RaplOptions ro;
    ro.force = options_.rapl_force;
    ro.root = options_.rapl_root;
    RaplSelection sel = select_rapl(ro);
    rapl_reader_ = std::move(sel.reader);
    if (!rapl_reader_) rapl_why_ = "no RAPL reader: " + sel.why_none();
  } else {
    rapl_why_ = "RAPL not requested (--meters)";
  }
  if (options_.hwmon) {
    HwmonScan scan = scan_hwmon(options_.sysfs_root);
    auto totals = hwmon_total_channels(scan.channels);
    if (totals.empty()) hwmon_why_ = "no hwmon meter: " + scan.why_none;
    else hwmon_ = std::make_unique<HwmonMeter>(std::move(totals));
  }
  if (options_.battery) {
    BatteryScan scan = scan_batteries(options_.sysfs_root);
    if (const Battery* b = scan.first_available()) {
      const auto window = std::chrono::nanoseconds(static_cast<long long>(options_.energy_window_s * 1e9));
      battery_ = std::make_unique<BatteryMeter>(*b, battery_poll_period(window));
    } else {
      std::string why = scan.why_none;
      for (const auto& b : scan.batteries) why += (why.empty() ? "" : "; ") + b.why;
      battery_why_ = "no battery meter: " + why;
    }
  }
}

std::string Runner::hwmon_status() const { return hwmon_ ? "available: " + hwmon_->source() : hwmon_why_; }
std::string Runner::battery_status() const { return battery_ ? "available: " + battery_->source() : battery_why_; }

Runner::~Runner() = default;

const std::vector<CounterEvent>& Runner::counter_events() const {
  static const std::vector<CounterEvent> none;
  return counters_ ? counters_->events() : none;
}

std::string Runner::cpu_time_meter() const { return task_clock_ >= 0 ? "task-clock" : "thread-cputime"; }

std::string Runner::rapl_status() const {
  return rapl_reader_ ? "available: " + rapl_reader_->name() : rapl_why_;
}

OpMeasurement Runner::run(const std::string& label, const std::function<void()>& op, std::size_t frames,
                          std::size_t values) {
  return run_interleaved({Candidate{label, op, frames, values}}).ops.front();
}

namespace {

// Calibration sets the calls per repetition. A first, cold call can be ten times slower than a warm
// one, and too few calls per repetition let the meters' own start/stop cost into every sample: so
// after it, batches of 1, 2, 4, ... warm calls until one lasts an eighth of a repetition. Thread CPU
// time, not wall time: a batch that another process preempted would otherwise set a few calls per
// repetition where hundreds are due (seen on a loaded VM: 4 calls instead of 852, per-frame cost 3.5×).
std::vector<OpState> calibrated_ops(const std::vector<Candidate>& ops, std::size_t nev, const RunnerOptions& o) {
  std::vector<OpState> st(ops.size());
  for (std::size_t i = 0; i < ops.size(); ++i) {
    OpState& s = st[i];
    s.c = &ops[i];
    s.ev.resize(nev);
    s.running_min.assign(nev, 1.0);
    s.ev_complete.assign(nev, true);
    ops[i].op();
    s.calls = calls_for(ops[i].op, o.rep_seconds);
  }
  return st;
}

// Warm-up, interleaved: until each operation's CPU time per call settles. The warm calls' median CPU time
// is then a steadier estimate than calibration's one batch: where the two disagree by more than 2×, the
// calls per repetition follow the warm-up.
void warm_up(std::vector<OpState>& st, const RunnerOptions& o) {
  const auto warm_k = static_cast<std::size_t>(std::max(1, o.warmup_k));
  for (bool any = true; any;) {
    any = false;
    for (OpState& s : st) {
      if (s.warm_done) continue;
      any = true;
      const std::uint64_t w0 = steady_now_ns(), c0 = thread_cpu_now_ns();
      for (std::size_t k = 0; k < s.calls; ++k) s.c->op();
      const std::uint64_t c1 = thread_cpu_now_ns(), w1 = steady_now_ns();
      s.warm.push_back(static_cast<double>(c1 - c0) / static_cast<double>(s.calls));
      s.warm_s += static_cast<double>(w1 - w0) * 1e-9;
      if (static_cast<int>(s.warm.size()) >= o.warmup_min && stats::warm(s.warm, warm_k, o.warmup_tolerance)) {
        s.warm_done = s.warmed = true;
      } else if (static_cast<int>(s.warm.size()) >= o.warmup_max_reps || s.warm_s >= o.warmup_max_seconds) {
        s.warm_done = true;
      }
    }
  }
  for (OpState& s : st) {
    const auto k = std::min<std::size_t>(s.warm.size(), warm_k);
    if (k == 0) continue;
    const double call_ns = std::max(1.0, stats::median(std::span<const double>(s.warm).last(k)));
    const double want = std::clamp(std::ceil(o.rep_seconds * 1e9 / call_ns), 1.0, 65536.0);
    const double have = static_cast<double>(s.calls);
    if (want > 2 * have || want < have / 2) s.calls = static_cast<std::size_t>(want);
  }
}

// The meters of the timed repetitions: the counters when any opened, the task-clock and cycles events
// among them (-1: none).
struct RepMeters {
  CounterGroup* counters = nullptr;
  std::size_t nev = 0;
  int task_clock = -1, cycles_event = -1;
};

// One timed repetition of `s`, with the thread's switches around it, outside the meters' bracket; then
// the stopping rule on its headline meter (perf cycles where opened, else CPU time).
void time_repetition(OpState& s, const RepMeters& m, ClockMeter& clock, const RunnerOptions& timing) {
  const SchedulerEvents& scheduler = thread_scheduler_events();
  const auto events0 = scheduler.read();
  const auto switches0 = thread_switches();
  if (m.counters) m.counters->start();
  const std::uint64_t c0 = thread_cpu_now_ns();
  clock.start();
  for (std::size_t k = 0; k < s.calls; ++k) s.c->op();
  clock.stop();
  const std::uint64_t c1 = thread_cpu_now_ns();
  if (m.counters) m.counters->stop();
  MachineState rep;
  add_switches(rep, switches0, thread_switches(), events0, scheduler.read());
  s.switches.push_back(std::move(rep));
  s.wall.push_back(s.per_frame(static_cast<double>(clock.elapsed_ns())));
  s.cpu_thread.push_back(s.per_frame(static_cast<double>(c1 - c0)));
  if (tsc_supported()) s.tsc.push_back(s.per_frame(static_cast<double>(clock.elapsed_tsc())));
  s.timed_s += static_cast<double>(clock.elapsed_ns()) * 1e-9;
  for (std::size_t e = 0; m.counters && e < m.nev; ++e) {
    if (auto v = m.counters->value(e)) {
      s.ev[e].push_back(s.per_frame(v->value));
      s.running_min[e] = std::min(s.running_min[e], v->running_fraction);
    } else {
      s.ev_complete[e] = false;
    }
  }
  if (m.task_clock >= 0) {
    const auto& tc = s.ev[static_cast<std::size_t>(m.task_clock)];
    if (s.ev_complete[static_cast<std::size_t>(m.task_clock)]) s.cpu_task.push_back(tc.back());
    else s.task_complete = false;
  }
  const std::vector<double>& headline =
      m.cycles_event >= 0 && s.ev_complete[static_cast<std::size_t>(m.cycles_event)]
          ? s.ev[static_cast<std::size_t>(m.cycles_event)]
          : (m.task_clock >= 0 && s.task_complete ? s.cpu_task : s.cpu_thread);
  s.stop = stop_rule(headline, s.timed_s, timing);
  s.done = !s.stop.empty();
}

// Timed repetitions, interleaved, until each operation's median is tight enough or capped; the machine's
// state between the first and the last, with the mean of the tasks wanting a CPU over the passes.
MachineState time_interleaved(std::vector<OpState>& st, const RepMeters& m, const RunnerOptions& timing,
                              const std::string& state_root, int cpu) {
  ClockMeter clock;
  const StateSnapshot state_before = read_state(state_root, cpu);
  double running_sum = 0;
  int running_reads = 0;
  for (bool any = true; any;) {
    any = false;
    for (OpState& s : st) {
      if (s.done) continue;
      any = true;
      time_repetition(s, m, clock, timing);
    }
    // The tasks wanting a CPU, once per pass over the operations: their mean is the round's figure.
    if (auto n = read_running_tasks(state_root)) running_sum += *n, ++running_reads;
  }
  MachineState state = state_between(state_before, read_state(state_root, cpu));
  if (running_reads > 0) state.running_tasks = running_sum / running_reads;
  return state;
}

std::vector<CounterFigure> counter_figures(const std::vector<CounterEvent>& events, OpState& s) {
  std::vector<CounterFigure> out;
  for (std::size_t e = 0; e < events.size(); ++e) {
    CounterFigure f;
    f.event = events[e].name;
    f.unit = events[e].unit;
    if (events[e].opened && s.ev_complete[e] && !s.ev[e].empty()) {
      f.per_frame = std::move(s.ev[e]);
      f.provenance = Provenance::measured("perf:" + events[e].name);
      f.running_fraction_min = s.running_min[e];
    } else {
      f.provenance = Provenance::unavailable(
          events[e].opened ? "perf:" + events[e].name + " opened but not scheduled in every repetition"
                           : "perf:" + events[e].name + ": " + events[e].reason);
    }
    out.push_back(std::move(f));
  }
  return out;
}

// One operation's figures: its samples moved out of `s`, each repetition's state the group's with the
// thread's own switches.
OpMeasurement measurement_of(const Candidate& op, OpState& s, const GroupMeasurement& g, int task_clock,
                             const CounterGroup* counters) {
  OpMeasurement r;
  r.label = op.label;
  r.frames_per_call = op.frames;
  r.values_per_call = op.values;
  r.reps = s.wall.size();
  r.rounds.assign(r.reps, 1);
  for (MachineState& rep : s.switches) {
    MachineState m = g.state;
    m.why.clear();  // the group's reasons stay on g.state
    m.involuntary_switches = rep.involuntary_switches;
    m.voluntary_switches = rep.voluntary_switches;
    m.context_switches = rep.context_switches;
    m.cpu_migrations = rep.cpu_migrations;
    r.state.push_back(std::move(m));
  }
  r.calls_per_rep = s.calls;
  r.warmup_reps = s.warm.size();
  r.warmed = s.warmed;
  r.stop = s.stop;
  r.timed_seconds = s.timed_s;
  r.cpu_pinned = g.cpu;
  r.tsc_hz = tsc_supported() ? tsc_calibration().hz : 0;
  r.wall = {"decode_wall_ns_per_frame", "ns", "steady_clock", std::move(s.wall)};
  if (task_clock >= 0 && s.task_complete)
    r.cpu = {"decode_cpu_ns_per_frame", "ns", "task-clock", std::move(s.cpu_task)};
  else
    r.cpu = {"decode_cpu_ns_per_frame", "ns", "thread-cputime", std::move(s.cpu_thread)};
  if (!s.tsc.empty()) r.tsc = report::SampleSeries{"decode_tsc_ticks_per_frame", "ticks", "tsc", std::move(s.tsc)};
  if (counters) r.counters = counter_figures(counters->events(), s);
  return r;
}

}  // namespace

GroupMeasurement Runner::run_interleaved(const std::vector<Candidate>& ops, const RoundOptions& round) {
  RunnerOptions timing = options_;
  if (round.min_reps) timing.min_reps = *round.min_reps;
  if (round.min_seconds) timing.min_seconds = *round.min_seconds;
  if (round.max_seconds) timing.max_seconds = *round.max_seconds;
  GroupMeasurement g;
  const std::uint64_t g0 = steady_now_ns();
  g.load_before = load_average_1min();
  Pin pin(options_.pin_cpu);
  g.cpu = pin.cpu();
  g.pinning = pin.note();

  RepMeters meters;
  const bool have_counters = counters_ && counters_->opened_count() > 0;
  meters.counters = have_counters ? counters_.get() : nullptr;
  meters.nev = counters_ ? counters_->events().size() : 0;
  meters.task_clock = task_clock_;
  for (std::size_t e = 0; have_counters && e < meters.nev; ++e)
    if (counters_->events()[e].opened && counters_->events()[e].name == "cycles") meters.cycles_event = static_cast<int>(e);

  std::vector<OpState> st = calibrated_ops(ops, meters.nev, options_);
  warm_up(st, options_);
  g.state = time_interleaved(st, meters, timing, options_.state_root, g.cpu);
  for (std::size_t i = 0; i < ops.size(); ++i) g.ops.push_back(measurement_of(ops[i], st[i], g, task_clock_, counters_.get()));

  if (rapl_reader_ && round.energy) {
    EnergyIntervalOptions eo;
    eo.min_interval = std::chrono::nanoseconds(static_cast<long long>(options_.rapl_min_seconds * 1e9));
    eo.measure_idle = options_.rapl_idle;
    eo.max_repetitions = options_.rapl_max_repetitions;
    eo.idle_wait = options_.rapl_idle_wait;
    for (std::size_t i = 0; i < ops.size(); ++i)
      g.ops[i].energy = measure_energy_interval(*rapl_reader_, ops[i].op, ops[i].frames, eo);
  } else {
    for (auto& r : g.ops) r.energy_unavailable = rapl_reader_ ? "RAPL read in another round" : rapl_why_;
  }
  std::vector<WindowMeter*> window_meters;
  for (WindowMeter* m : {hwmon_.get(), battery_.get()})
    if (m) window_meters.push_back(m);
  for (std::size_t i = 0; i < ops.size(); ++i) {
    OpMeasurement& r = g.ops[i];
    r.hwmon_unavailable = hwmon_ ? "hwmon read in another round" : hwmon_why_;
    r.battery_unavailable = battery_ ? "battery read in another round" : battery_why_;
    if (window_meters.empty() || !round.energy || !ops[i].window_energy) continue;
    WindowOptions wo;
    wo.window = std::chrono::nanoseconds(static_cast<long long>(options_.energy_window_s * 1e9));
    wo.pairs = options_.energy_window_pairs;
    wo.max_repetitions = options_.rapl_max_repetitions;
    auto results = measure_window_energy(window_meters, ops[i].op, ops[i].frames, wo);
    for (auto& w : results) (w.meter == "hwmon" ? r.hwmon_energy : r.battery_energy) = std::move(w);
  }
  g.load_after = load_average_1min();
  g.seconds = static_cast<double>(steady_now_ns() - g0) * 1e-9;
  return g;
}

void append_round(OpMeasurement& into, OpMeasurement&& round) {
  const int next = into.rounds.empty() ? 1 : into.rounds.back() + 1;
  into.rounds.insert(into.rounds.end(), round.reps, next);
  auto append = [](std::vector<double>& to, std::vector<double>& from) { to.insert(to.end(), from.begin(), from.end()); };
  into.reps += round.reps;
  into.warmup_reps += round.warmup_reps;
  into.warmed = into.warmed && round.warmed;
  if (round.stop != into.stop && (", " + into.stop + ",").find(", " + round.stop + ",") == std::string::npos)
    into.stop += ", " + round.stop;
  into.timed_seconds += round.timed_seconds;
  into.calls_per_rep = std::max(into.calls_per_rep, round.calls_per_rep);
  append(into.wall.values, round.wall.values);
  if (into.state.size() + round.reps == into.reps && round.state.size() == round.reps)
    into.state.insert(into.state.end(), round.state.begin(), round.state.end());
  else
    into.state.clear();  // a round without state: none, rather than misaligned rows
  // Both CPU-time meters read the thread's CPU time; where a round fell back, the label names both.
  if (into.cpu.meter != round.cpu.meter && into.cpu.meter.find(round.cpu.meter) == std::string::npos)
    into.cpu.meter += " and " + round.cpu.meter;
  append(into.cpu.values, round.cpu.values);
  if (into.tsc && round.tsc) append(into.tsc->values, round.tsc->values);
  else into.tsc.reset();
  for (CounterFigure& f : into.counters) {
    const CounterFigure* r = round.counter(f.event);
    if (f.per_frame.empty()) continue;
    if (!r || r->per_frame.empty()) {
      f.per_frame.clear();
      f.provenance = Provenance::unavailable("perf:" + f.event + " not measured in every round");
      continue;
    }
    f.per_frame.insert(f.per_frame.end(), r->per_frame.begin(), r->per_frame.end());
    f.running_fraction_min = std::min(f.running_fraction_min, r->running_fraction_min);
  }
}

const CounterFigure* OpMeasurement::counter(const std::string& event) const {
  for (const auto& c : counters)
    if (c.event == event) return &c;
  return nullptr;
}

namespace {
std::optional<report::SampleSeries> counter_samples(const OpMeasurement& m, const std::string& event, const std::string& measure) {
  const CounterFigure* c = m.counter(event);
  if (!c || c->per_frame.empty()) return std::nullopt;
  return report::SampleSeries{measure, c->unit.empty() ? event : c->unit, "perf:" + event, c->per_frame};
}
}  // namespace

std::optional<report::SampleSeries> OpMeasurement::cycles() const { return counter_samples(*this, "cycles", "decode_cycles_per_frame"); }

std::optional<report::SampleSeries> OpMeasurement::instructions() const {
  return counter_samples(*this, "instructions", "decode_instructions_per_frame");
}

report::SampleSeries OpMeasurement::cost() const {
  if (auto c = cycles()) return std::move(*c);
  return cpu;
}

Measurement OpMeasurement::cycles_per_frame() const {
  if (const CounterFigure* c = counter("cycles"); c && !c->per_frame.empty())
    return {"decode_cycles_per_frame", stats::median(c->per_frame), "cycles", c->provenance, c->running_fraction_min};
  const CounterFigure* c = counter("cycles");
  return Measurement::unavailable("decode_cycles_per_frame", "cycles",
                                  c ? c->provenance.detail : "perf:cycles not requested (--meters)");
}

Measurement OpMeasurement::instructions_per_frame() const {
  if (const CounterFigure* c = counter("instructions"); c && !c->per_frame.empty())
    return {"decode_instructions_per_frame", stats::median(c->per_frame), "instructions", c->provenance,
            c->running_fraction_min};
  const CounterFigure* c = counter("instructions");
  return Measurement::unavailable("decode_instructions_per_frame", "instructions",
                                  c ? c->provenance.detail : "perf:instructions not requested (--meters)");
}

Measurement OpMeasurement::cpu_ns_per_frame() const {
  if (cpu.values.empty()) return Measurement::unavailable("decode_cpu_ns_per_frame", "ns", "not timed");
  return {"decode_cpu_ns_per_frame", stats::median(cpu.values), "ns",
          Provenance::measured(cpu.meter == "task-clock" ? "perf:task-clock (thread CPU time)"
                                                         : "thread-cputime (CLOCK_THREAD_CPUTIME_ID)"),
          1.0};
}

Measurement OpMeasurement::cost_per_frame() const {
  if (auto c = cycles_per_frame(); c.value) return {"decode_cost_per_frame", c.value, c.unit, c.provenance, c.running_fraction};
  Measurement m = cpu_ns_per_frame();
  m.name = "decode_cost_per_frame";
  return m;
}

Measurement OpMeasurement::wall_ns_per_frame() const {
  if (wall.values.empty()) return Measurement::unavailable("decode_wall_ns_per_frame", "ns", "not timed");
  return {"decode_wall_ns_per_frame", stats::median(wall.values), "ns", Provenance::measured("steady_clock"), 1.0};
}

Measurement OpMeasurement::tsc_ticks_per_frame() const {
  if (!tsc) return Measurement::unavailable("decode_tsc_ticks_per_frame", "ticks", "no TSC or generic timer on this CPU");
  return {"decode_tsc_ticks_per_frame", stats::median(tsc->values), "ticks",
          Provenance::measured(fmt::format("{} reference ticks at {:.0f} Hz, wall time, not core cycles",
                                           reference_counter_label(), tsc_hz)), 1.0};
}

Measurement OpMeasurement::rapl_energy_per_frame_J() const {
  if (!energy) return Measurement::unavailable("energy_per_frame", "J", energy_unavailable);
  std::string warned;
  for (const auto& w : energy->warnings) warned += "; warning: " + w;
  Measurement m = package_energy(*energy).per_frame;  // every package domain summed (multi-socket)
  m.provenance.detail += warned;
  return m;
}

Measurement OpMeasurement::hwmon_energy_per_frame_J() const {
  return hwmon_energy ? hwmon_energy->per_frame() : Measurement::unavailable("energy_per_frame", "J", hwmon_unavailable);
}

Measurement OpMeasurement::battery_energy_per_frame_J() const {
  return battery_energy ? battery_energy->per_frame() : Measurement::unavailable("energy_per_frame", "J", battery_unavailable);
}

std::vector<report::SampleSeries> OpMeasurement::all_samples() const {
  std::vector<report::SampleSeries> out{cpu, wall};
  if (auto c = cycles()) out.push_back(std::move(*c));
  if (auto i = instructions()) out.push_back(std::move(*i));
  if (tsc) out.push_back(*tsc);
  return out;
}

GroupMeasurement measure_decodes(Runner& runner, const std::vector<DecodeJob>& jobs,
                                 const std::vector<Candidate>& extra, const RoundOptions& round) {
  std::vector<Candidate> ops;
  for (const DecodeJob& j : jobs) {
    if (!j.codec || !j.reference || !j.out) throw std::logic_error("measure_decodes: incomplete job " + j.label);
    if (j.out->rows() != j.reference->rows() || j.out->cols() != j.reference->cols())
      throw std::logic_error("measure_decodes: output not preallocated to the reference's shape");
    j.out->setConstant(std::numeric_limits<float>::quiet_NaN());
    ops.push_back({j.label, [&j] { j.codec->decode(j.bytes, *j.out, j.label); },
                   static_cast<std::size_t>(j.reference->rows()), static_cast<std::size_t>(j.reference->size())});
  }
  ops.insert(ops.end(), extra.begin(), extra.end());
  GroupMeasurement g = runner.run_interleaved(ops, round);
  // bit-for-bit: a NaN left anywhere, or any differing value, fails
  for (const DecodeJob& j : jobs)
    if (std::memcmp(j.out->data(), j.reference->data(), sizeof(float) * static_cast<std::size_t>(j.reference->size())) != 0)
      throw std::runtime_error("decode of " + j.label + " under the runner differs from its reference output");
  return g;
}

OpMeasurement measure_decode(Runner& runner, const std::string& label, const Codec& codec,
                             std::span<const std::byte> bytes, const MotionMatrix& reference, MotionMatrix& out) {
  return measure_decodes(runner, {DecodeJob{label, &codec, bytes, &reference, &out}}).ops.front();
}

}  // namespace bap::bench
