#pragma once
// The machine's state over a timed interval: how much of it the hypervisor gave to someone else (steal),
// how many other tasks wanted a CPU (load average, running processes), how often the timed thread was
// switched out or moved (getrusage, perf software events), and the CPU's clock where cpufreq shows it.
// Every figure is read over exactly the interval, or is empty with the reason in `why`; none is invented.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bap {

// One line of /proc/stat ("cpu" or "cpuN"), in USER_HZ ticks.
struct CpuTicks {
  std::uint64_t user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  bool has_steal = false;  // kernels before 2.6.11 write no steal column
  // Every tick of the line but guest and guest_nice, which user and nice already hold.
  std::uint64_t total() const { return user + nice + system + idle + iowait + irq + softirq + steal; }
};

struct ProcStat {
  CpuTicks all;                       // the "cpu" line: every CPU summed
  std::map<int, CpuTicks> cpus;       // "cpuN" lines
};
// Empty when the text has no "cpu" line of at least 4 numbers.
std::optional<ProcStat> parse_proc_stat(const std::string& text);

struct LoadAverage {
  double one = 0, five = 0, fifteen = 0;
  int running = 0, tasks = 0;  // "2/345": runnable scheduling entities / all
};
// "0.52 0.58 0.59 2/345 12345"; empty when malformed.
std::optional<LoadAverage> parse_loadavg(const std::string& text);

// The calling thread's context switches so far (getrusage RUSAGE_THREAD); empty where unsupported.
struct ThreadSwitches {
  std::int64_t voluntary = 0, involuntary = 0;
};
std::optional<ThreadSwitches> thread_switches();

// Context switches and CPU migrations of the calling thread, from the perf software events. They count
// in the kernel: opened with exclude_kernel they read 0, so where kernel counting is refused
// (perf_event_paranoid ≥ 2 without CAP_PERFMON) they are unavailable, with why, never a zero.
class SchedulerEvents {
 public:
  SchedulerEvents();
  ~SchedulerEvents();
  SchedulerEvents(const SchedulerEvents&) = delete;
  SchedulerEvents& operator=(const SchedulerEvents&) = delete;
  bool available() const { return fd_cs_ >= 0 && fd_mig_ >= 0; }
  const std::string& why() const { return why_; }
  struct Counts {
    std::uint64_t context_switches = 0, cpu_migrations = 0;
  };
  // Running totals since opening; empty when unavailable or a read fails.
  std::optional<Counts> read() const;

 private:
  int fd_cs_ = -1, fd_mig_ = -1;
  std::string why_;
};

// The calling thread's SchedulerEvents, opened on its first use in that thread (the events count one thread).
const SchedulerEvents& thread_scheduler_events();

// /proc/loadavg's running count now (cheap: one small file); empty when unreadable.
std::optional<int> read_running_tasks(const std::filesystem::path& root = "/");

// The machine at one moment: /proc/stat, /proc/loadavg and cpufreq of `cpu` under `root` (fixture trees in
// tests), each present or with why not.
struct StateSnapshot {
  std::uint64_t steady_ns = 0;
  int cpu = -1;  // the CPU the timed thread runs on; -1: not pinned (steal then counts every CPU)
  std::optional<ProcStat> stat;
  std::optional<LoadAverage> load;
  std::optional<double> cpu_khz;  // scaling_cur_freq, else cpuinfo_cur_freq
  std::string stat_why, load_why, freq_why;
};
StateSnapshot read_state(const std::filesystem::path& root = "/", int cpu = -1);

// The machine over one interval, or one repetition in it. Per-interval figures (steal, load, running
// processes, frequency) are shared by the repetitions timed in it; the switch counts are per repetition.
struct MachineState {
  double seconds = 0;                        // the interval the per-interval figures cover
  std::optional<double> steal_pct;           // Δsteal / Δall ticks of the timed CPU (or all CPUs), %
  std::optional<double> load_1min;           // /proc/loadavg at the interval's end
  std::optional<double> running_tasks;       // /proc/loadavg's running tasks at its end (this thread included)
  std::optional<double> cpu_mhz;             // cpufreq at its end
  std::optional<double> involuntary_switches, voluntary_switches;  // of the timed thread (getrusage)
  std::optional<double> context_switches, cpu_migrations;         // of the timed thread (perf software events)
  std::vector<std::string> why;              // for each empty per-interval figure, why
};
// The per-interval figures between two snapshots of one root (switch counts stay empty).
MachineState state_between(const StateSnapshot& before, const StateSnapshot& after);

// Brackets one interval in the calling thread: the per-interval figures and the thread's switches over it.
class StateMeter {
 public:
  explicit StateMeter(std::filesystem::path root = "/") : root_(std::move(root)) {}
  void start(int cpu = -1);
  MachineState stop();

 private:
  std::filesystem::path root_;
  StateSnapshot before_;
  std::optional<ThreadSwitches> switches_;
  std::optional<SchedulerEvents::Counts> events_;
};
// Adds the switch counts between two readings to `m` (each left empty where either reading is).
void add_switches(MachineState& m, const std::optional<ThreadSwitches>& before, const std::optional<ThreadSwitches>& after,
                  const std::optional<SchedulerEvents::Counts>& events_before,
                  const std::optional<SchedulerEvents::Counts>& events_after);

// Every signal: samples.csv's column, its unit, and where it comes from (machine.json "machine_state").
struct StateSignal {
  const char* column;
  const char* unit;
  const char* source;
};
const std::vector<StateSignal>& machine_state_signals();
// The value of one signal by its column name; empty when not recorded.
std::optional<double> state_value(const MachineState& s, const std::string& column);
void set_state_value(MachineState& s, const std::string& column, double v);

// The signals that were recorded and the ones that were not, with why: machine.json's "machine_state".
nlohmann::json machine_state_json(const StateSnapshot& at_start, const MachineState& start_interval,
                                  const SchedulerEvents* events);

// The state over `seconds` from now, read `samples` times: steal over the whole span, running processes
// their mean (an instant's count is noisy); `first` gets the first snapshot (its load average).
MachineState watch_state(const std::filesystem::path& root, double seconds, int samples, StateSnapshot* first);

// One line for a person: "load average 1.32 0.80 0.41, 3 running processes, steal 0.0 % over 0.20 s".
std::string describe_state(const StateSnapshot& snapshot, const MachineState& interval);
// Busy: running processes besides this one at least half the online CPUs, the 1-minute load average at
// least the online CPUs, or steal at least 5 %. `why` names which.
bool state_busy(const StateSnapshot& snapshot, const MachineState& interval, int online_cpus, std::string* why = nullptr);

}  // namespace bap
