#include "energy/machine_state.h"

#include <fmt/format.h>
#include <linux/perf_event.h>
#include <sys/ioctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>

#include "energy/clock.h"
#include "energy/impl/sysfs.h"

namespace bap {
namespace {

using energy_impl::errno_text;
using energy_impl::read_small_file;
using energy_impl::under_root;

// Whitespace-separated words of one line.
std::vector<std::string> words_of(const std::string& line) {
  std::vector<std::string> w;
  std::istringstream in(line);
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

std::optional<CpuTicks> ticks_of(const std::vector<std::string>& w) {
  // cpu user nice system idle [iowait irq softirq [steal [guest guest_nice]]]
  if (w.size() < 5) return std::nullopt;
  std::uint64_t v[8] = {};
  for (std::size_t i = 1; i < w.size() && i <= 8; ++i) {
    auto n = energy_impl::parse_u64(w[i]);
    if (!n) return std::nullopt;
    v[i - 1] = *n;
  }
  return CpuTicks{v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], w.size() >= 9};
}

int open_software_event(std::uint64_t config) {
  perf_event_attr a{};
  a.size = sizeof a;
  a.type = PERF_TYPE_SOFTWARE;
  a.config = config;
  a.exclude_hv = 1;
  // exclude_kernel stays 0: a context switch happens in the kernel, and with it set the count is 0.
  return static_cast<int>(::syscall(SYS_perf_event_open, &a, 0, -1, -1, PERF_FLAG_FD_CLOEXEC));
}

}  // namespace

std::optional<ProcStat> parse_proc_stat(const std::string& text) {
  ProcStat s;
  bool have_all = false;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("cpu", 0) == 0) {
      const auto w = words_of(line);
      if (w.empty()) continue;
      auto t = ticks_of(w);
      if (!t) continue;
      if (w[0] == "cpu") {
        s.all = *t;
        have_all = true;
      } else if (auto n = energy_impl::parse_u64(w[0].substr(3)); n && *n < 1u << 20) {
        s.cpus[static_cast<int>(*n)] = *t;
      }
    }
  }
  if (!have_all) return std::nullopt;
  return s;
}

std::optional<LoadAverage> parse_loadavg(const std::string& text) {
  const auto w = words_of(text);
  if (w.size() < 4) return std::nullopt;
  LoadAverage l;
  auto one = energy_impl::parse_double(w[0]), five = energy_impl::parse_double(w[1]),
       fifteen = energy_impl::parse_double(w[2]);
  const auto slash = w[3].find('/');
  if (!one || !five || !fifteen || slash == std::string::npos) return std::nullopt;
  auto running = energy_impl::parse_u64(w[3].substr(0, slash)), tasks = energy_impl::parse_u64(w[3].substr(slash + 1));
  if (!running || !tasks || *one < 0 || *five < 0 || *fifteen < 0) return std::nullopt;
  l.one = *one, l.five = *five, l.fifteen = *fifteen;
  l.running = static_cast<int>(*running);
  l.tasks = static_cast<int>(*tasks);
  return l;
}

std::optional<ThreadSwitches> thread_switches() {
  rusage u{};
  if (::getrusage(RUSAGE_THREAD, &u) != 0) return std::nullopt;
  return ThreadSwitches{u.ru_nvcsw, u.ru_nivcsw};
}

SchedulerEvents::SchedulerEvents() {
  fd_cs_ = open_software_event(PERF_COUNT_SW_CONTEXT_SWITCHES);
  const int err = errno;
  if (fd_cs_ < 0) {
    why_ = fmt::format("perf_event_open(context-switches) with kernel counting: {}{}", errno_text(err),
                       err == EACCES || err == EPERM
                           ? " (perf_event_paranoid ≥ 2 without CAP_PERFMON; with exclude_kernel they count 0)"
                           : "");
    return;
  }
  fd_mig_ = open_software_event(PERF_COUNT_SW_CPU_MIGRATIONS);
  if (fd_mig_ < 0) {
    why_ = "perf_event_open(cpu-migrations): " + errno_text(errno);
    ::close(fd_cs_);
    fd_cs_ = -1;
  }
}

SchedulerEvents::~SchedulerEvents() {
  if (fd_cs_ >= 0) ::close(fd_cs_);
  if (fd_mig_ >= 0) ::close(fd_mig_);
}

std::optional<SchedulerEvents::Counts> SchedulerEvents::read() const {
  if (!available()) return std::nullopt;
  std::uint64_t cs = 0, mig = 0;
  if (::read(fd_cs_, &cs, sizeof cs) != sizeof cs || ::read(fd_mig_, &mig, sizeof mig) != sizeof mig) return std::nullopt;
  return Counts{cs, mig};
}

const SchedulerEvents& thread_scheduler_events() {
  thread_local const SchedulerEvents events;
  return events;
}

void add_switches(MachineState& m, const std::optional<ThreadSwitches>& a, const std::optional<ThreadSwitches>& b,
                  const std::optional<SchedulerEvents::Counts>& ea, const std::optional<SchedulerEvents::Counts>& eb) {
  if (a && b) {
    m.involuntary_switches = static_cast<double>(b->involuntary - a->involuntary);
    m.voluntary_switches = static_cast<double>(b->voluntary - a->voluntary);
  }
  if (ea && eb) {
    m.context_switches = static_cast<double>(eb->context_switches - ea->context_switches);
    m.cpu_migrations = static_cast<double>(eb->cpu_migrations - ea->cpu_migrations);
  }
}

void StateMeter::start(int cpu) {
  before_ = read_state(root_, cpu);
  events_ = thread_scheduler_events().read();
  switches_ = thread_switches();
}

MachineState StateMeter::stop() {
  const auto switches = thread_switches();
  const auto events = thread_scheduler_events().read();
  MachineState m = state_between(before_, read_state(root_, before_.cpu));
  add_switches(m, switches_, switches, events_, events);
  return m;
}

std::optional<int> read_running_tasks(const std::filesystem::path& root) {
  const auto t = read_small_file(under_root(root, "/proc/loadavg"));
  if (!t.ok()) return std::nullopt;
  auto l = parse_loadavg(t.text);
  if (!l) return std::nullopt;
  return l->running;
}

StateSnapshot read_state(const std::filesystem::path& root, int cpu) {
  StateSnapshot s;
  s.steady_ns = steady_now_ns();
  s.cpu = cpu;
  const auto stat = read_small_file(under_root(root, "/proc/stat"));
  if (!stat.ok()) s.stat_why = "/proc/stat: " + errno_text(stat.error);
  else if (!(s.stat = parse_proc_stat(stat.text))) s.stat_why = "/proc/stat: no cpu line";
  const auto load = read_small_file(under_root(root, "/proc/loadavg"));
  if (!load.ok()) s.load_why = "/proc/loadavg: " + errno_text(load.error);
  else if (!(s.load = parse_loadavg(load.text))) s.load_why = "/proc/loadavg: malformed '" + load.text + "'";
  const std::string dir = fmt::format("/sys/devices/system/cpu/cpu{}/cpufreq/", cpu >= 0 ? cpu : 0);
  for (const char* f : {"scaling_cur_freq", "cpuinfo_cur_freq"}) {
    const auto t = read_small_file(under_root(root, dir + f));
    if (t.ok()) {
      if (auto v = energy_impl::parse_double(t.text); v && *v > 0) {
        s.cpu_khz = *v;
        break;
      }
    }
  }
  if (!s.cpu_khz) s.freq_why = "no cpufreq: " + dir + "scaling_cur_freq unreadable (a VM without cpufreq exposes none)";
  return s;
}

MachineState state_between(const StateSnapshot& a, const StateSnapshot& b) {
  MachineState m;
  m.seconds = b.steady_ns > a.steady_ns ? static_cast<double>(b.steady_ns - a.steady_ns) * 1e-9 : 0;
  if (a.stat && b.stat) {
    const CpuTicks* ta = &a.stat->all;
    const CpuTicks* tb = &b.stat->all;
    if (b.cpu >= 0 && a.cpu == b.cpu)
      if (auto ia = a.stat->cpus.find(b.cpu), ib = b.stat->cpus.find(b.cpu);
          ia != a.stat->cpus.end() && ib != b.stat->cpus.end())
        ta = &ia->second, tb = &ib->second;
    if (!ta->has_steal || !tb->has_steal)
      m.why.push_back("steal: this kernel's /proc/stat has no steal column");
    else if (tb->total() > ta->total() && tb->steal >= ta->steal)
      m.steal_pct = 100.0 * static_cast<double>(tb->steal - ta->steal) / static_cast<double>(tb->total() - ta->total());
    else
      m.why.push_back("steal: no /proc/stat tick passed in the interval (USER_HZ ticks are 10 ms)");
  } else {
    m.why.push_back("steal: " + (a.stat ? b.stat_why : a.stat_why));
  }
  if (b.load) {
    m.load_1min = b.load->one;
    m.running_tasks = b.load->running;
  } else {
    m.why.push_back("load average and running processes: " + b.load_why);
  }
  if (b.cpu_khz) m.cpu_mhz = *b.cpu_khz / 1000;
  else m.why.push_back("CPU frequency: " + b.freq_why);
  return m;
}

const std::vector<StateSignal>& machine_state_signals() {
  static const std::vector<StateSignal> s = {
      {"steal_pct", "%",
       "measured:/proc/stat steal ticks over all ticks of the timed CPU's cpuN line (every CPU's when not pinned), "
       "over the interval the sample was timed in (a decode round's timed repetitions, an encode or search call)"},
      {"load_1min", "tasks", "measured:/proc/loadavg 1-minute load average at the interval's end"},
      {"running_tasks", "tasks",
       "measured:/proc/loadavg running count (tasks running or runnable, this thread included): in a decode round the "
       "mean of readings after each pass over the interleaved operations, else at the interval's end"},
      {"cpu_mhz", "MHz", "measured:cpufreq scaling_cur_freq of the timed CPU at the interval's end"},
      {"involuntary_switches", "switches",
       "measured:getrusage(RUSAGE_THREAD) ru_nivcsw of the timed thread over the sample's repetition"},
      {"context_switches", "switches",
       "measured:perf software event context-switches of the timed thread over the sample's repetition"},
      {"cpu_migrations", "migrations",
       "measured:perf software event cpu-migrations of the timed thread over the sample's repetition"},
  };
  return s;
}

std::optional<double> state_value(const MachineState& s, const std::string& c) {
  if (c == "steal_pct") return s.steal_pct;
  if (c == "load_1min") return s.load_1min;
  if (c == "running_tasks") return s.running_tasks;
  if (c == "cpu_mhz") return s.cpu_mhz;
  if (c == "involuntary_switches") return s.involuntary_switches;
  if (c == "context_switches") return s.context_switches;
  if (c == "cpu_migrations") return s.cpu_migrations;
  return std::nullopt;
}

void set_state_value(MachineState& s, const std::string& c, double v) {
  if (c == "steal_pct") s.steal_pct = v;
  else if (c == "load_1min") s.load_1min = v;
  else if (c == "running_tasks") s.running_tasks = v;
  else if (c == "cpu_mhz") s.cpu_mhz = v;
  else if (c == "involuntary_switches") s.involuntary_switches = v;
  else if (c == "context_switches") s.context_switches = v;
  else if (c == "cpu_migrations") s.cpu_migrations = v;
}

nlohmann::json machine_state_json(const StateSnapshot& at_start, const MachineState& start, const SchedulerEvents* events) {
  nlohmann::json sig = nlohmann::json::object();
  for (const auto& s : machine_state_signals()) {
    std::string source = s.source;
    const std::string c = s.column;
    if (c == "cpu_mhz" && !at_start.cpu_khz) source = "unavailable:" + at_start.freq_why;
    if (c == "steal_pct" && !at_start.stat) source = "unavailable:" + at_start.stat_why;
    if ((c == "load_1min" || c == "running_tasks") && !at_start.load) source = "unavailable:" + at_start.load_why;
    if ((c == "context_switches" || c == "cpu_migrations") && events && !events->available())
      source = "unavailable:" + events->why();
    if (c == "involuntary_switches" && !thread_switches()) source = "unavailable:getrusage(RUSAGE_THREAD) failed";
    sig[c] = {{"unit", s.unit}, {"source", source}};
  }
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  nlohmann::json st = {{"seconds", start.seconds},
                       {"steal_pct", opt(start.steal_pct)},
                       {"running_tasks", opt(start.running_tasks)},
                       {"cpu_mhz", opt(start.cpu_mhz)},
                       {"why_missing", start.why}};
  if (at_start.load)
    st["load_average"] = {at_start.load->one, at_start.load->five, at_start.load->fifteen};
  else
    st["load_average"] = "unavailable: " + at_start.load_why;
  return {{"signals", sig},
          {"at_start", st},
          {"what", "samples.csv carries each signal per sample (columns named as here); `compare` judges a cell "
                   "unknown where its two runs differ in them"}};
}

std::string describe_state(const StateSnapshot& s, const MachineState& m) {
  std::string o = s.load ? fmt::format("load average {:.2f} {:.2f} {:.2f}", s.load->one, s.load->five, s.load->fifteen)
                         : "load average unavailable";
  o += m.running_tasks ? fmt::format(", {:.1f} running processes", *m.running_tasks) : ", running processes unavailable";
  o += fmt::format(", steal {} over {:.2f} s", m.steal_pct ? fmt::format("{:.1f} %", *m.steal_pct) : "unavailable",
                   m.seconds);
  return o;
}

MachineState watch_state(const std::filesystem::path& root, double seconds, int samples, StateSnapshot* first) {
  samples = std::max(2, samples);
  StateSnapshot a = read_state(root), b = a;
  double running = 0;
  int counted = 0;
  for (int i = 1; i < samples; ++i) {
    ::usleep(static_cast<useconds_t>(seconds / (samples - 1) * 1e6));
    b = read_state(root);
    if (b.load) running += b.load->running, ++counted;
  }
  MachineState m = state_between(a, b);
  if (counted > 0) m.running_tasks = running / counted;
  if (first) *first = std::move(a);
  return m;
}

bool state_busy(const StateSnapshot& s, const MachineState& m, int cpus, std::string* why) {
  std::vector<std::string> reasons;
  const double half = 0.5 * std::max(1, cpus);
  if (m.running_tasks && *m.running_tasks - 1.0 >= half)
    reasons.push_back(fmt::format("{:.1f} running processes besides this one", *m.running_tasks - 1.0));
  if (s.load && s.load->one >= std::max(1, cpus))
    reasons.push_back(fmt::format("1-minute load average {:.2f} on {} CPUs", s.load->one, cpus));
  if (m.steal_pct && *m.steal_pct >= 5.0) reasons.push_back(fmt::format("steal {:.1f} %", *m.steal_pct));
  if (why) {
    why->clear();
    for (const auto& r : reasons) *why += (why->empty() ? "" : ", ") + r;
  }
  return !reasons.empty();
}

}  // namespace bap
