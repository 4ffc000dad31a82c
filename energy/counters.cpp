#include "energy/counters.h"

#include <fmt/format.h>
#include <linux/perf_event.h>
#include <perfmon/pfmlib_perf_event.h>
#include <sys/ioctl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "energy/impl/sysfs.h"
#include "energy/machine.h"

namespace bap {
namespace {

int sys_perf_event_open(perf_event_attr* attr, pid_t pid, int cpu, int group_fd, unsigned long flags) {
  return static_cast<int>(::syscall(SYS_perf_event_open, attr, pid, cpu, group_fd, flags));
}

struct GenericEvent {
  const char* name;
  std::uint32_t type;
  std::uint64_t config;
};
// Used only when libpfm4 does not know a perf-style name (older libpfm builds).
constexpr GenericEvent kGenericEvents[] = {
    {"cycles", PERF_TYPE_HARDWARE, PERF_COUNT_HW_CPU_CYCLES},
    {"cpu-cycles", PERF_TYPE_HARDWARE, PERF_COUNT_HW_CPU_CYCLES},
    {"instructions", PERF_TYPE_HARDWARE, PERF_COUNT_HW_INSTRUCTIONS},
    {"ref-cycles", PERF_TYPE_HARDWARE, PERF_COUNT_HW_REF_CPU_CYCLES},
    {"cache-references", PERF_TYPE_HARDWARE, PERF_COUNT_HW_CACHE_REFERENCES},
    {"cache-misses", PERF_TYPE_HARDWARE, PERF_COUNT_HW_CACHE_MISSES},
    {"branches", PERF_TYPE_HARDWARE, PERF_COUNT_HW_BRANCH_INSTRUCTIONS},
    {"branch-misses", PERF_TYPE_HARDWARE, PERF_COUNT_HW_BRANCH_MISSES},
    {"bus-cycles", PERF_TYPE_HARDWARE, PERF_COUNT_HW_BUS_CYCLES},
    {"task-clock", PERF_TYPE_SOFTWARE, PERF_COUNT_SW_TASK_CLOCK},
    {"cpu-clock", PERF_TYPE_SOFTWARE, PERF_COUNT_SW_CPU_CLOCK},
    {"page-faults", PERF_TYPE_SOFTWARE, PERF_COUNT_SW_PAGE_FAULTS},
    {"context-switches", PERF_TYPE_SOFTWARE, PERF_COUNT_SW_CONTEXT_SWITCHES},
};

std::string unit_for(std::uint32_t type, std::uint64_t config) {
  if (type == PERF_TYPE_SOFTWARE && (config == PERF_COUNT_SW_TASK_CLOCK || config == PERF_COUNT_SW_CPU_CLOCK))
    return "ns";
  if (type == PERF_TYPE_HARDWARE) {
    if (config == PERF_COUNT_HW_CPU_CYCLES || config == PERF_COUNT_HW_BUS_CYCLES) return "cycles";
    if (config == PERF_COUNT_HW_REF_CPU_CYCLES) return "reference cycles";
    if (config == PERF_COUNT_HW_INSTRUCTIONS) return "instructions";
  }
  return "events";
}

bool is_hardware(std::uint32_t type) {
  return type != PERF_TYPE_SOFTWARE && type != PERF_TYPE_TRACEPOINT && type != PERF_TYPE_BREAKPOINT;
}

// Encodes `name` into attr, or says why not.
bool encode(const std::string& name, const CounterOptions& opt, perf_event_attr& attr, CounterEvent& ev) {
  std::memset(&attr, 0, sizeof attr);
  const std::string& init = pfm_init_error();
  int plm = PFM_PLM3 | (opt.count_kernel ? PFM_PLM0 : 0) | (opt.count_hypervisor ? PFM_PLMH : 0);
  int ret = PFM_ERR_NOINIT;
  if (init.empty()) {
    pfm_perf_encode_arg_t arg;
    std::memset(&arg, 0, sizeof arg);
    arg.attr = &attr;
    arg.size = sizeof arg;
    char* fstr = nullptr;
    arg.fstr = &fstr;
    ret = pfm_get_os_event_encoding(name.c_str(), plm, PFM_OS_PERF_EVENT_EXT, &arg);
    if (fstr) {
      ev.encoding = fstr;
      std::free(fstr);
    }
  }
  if (ret != PFM_SUCCESS) {
    for (const auto& g : kGenericEvents) {
      if (name == g.name) {
        std::memset(&attr, 0, sizeof attr);
        attr.type = g.type;
        attr.config = g.config;
        ev.encoding = fmt::format("type={} config={:#x} (perf generic event; libpfm4: {})", g.type, g.config,
                                  init.empty() ? pfm_strerror(ret) : init);
        ret = PFM_SUCCESS;
        break;
      }
    }
  }
  if (ret != PFM_SUCCESS) {
    if (ret == PFM_ERR_NOTFOUND) {
      ev.drop = CounterDrop::unknown_name;
      ev.reason = fmt::format("unknown event name '{}' (libpfm4 knows no such event for the PMUs it detected here)", name);
    } else {
      ev.drop = CounterDrop::invalid_spec;
      ev.reason = fmt::format("cannot encode '{}': {}", name, init.empty() ? pfm_strerror(ret) : init);
    }
    return false;
  }
  attr.size = sizeof attr;
  attr.exclude_kernel = opt.count_kernel ? 0 : 1;
  attr.exclude_hv = opt.count_hypervisor ? 0 : 1;
  attr.read_format = PERF_FORMAT_GROUP | PERF_FORMAT_TOTAL_TIME_ENABLED | PERF_FORMAT_TOTAL_TIME_RUNNING;
  attr.inherit = opt.inherit ? 1 : 0;
  attr.sample_period = 0;
  attr.sample_type = 0;
  ev.type = attr.type;
  ev.config = attr.config;
  ev.unit = unit_for(attr.type, attr.config);
  return true;
}

}  // namespace

std::string_view to_string(CounterDrop drop) {
  switch (drop) {
    case CounterDrop::none: return "none";
    case CounterDrop::unknown_name: return "unknown-name";
    case CounterDrop::invalid_spec: return "invalid-spec";
    case CounterDrop::not_supported: return "not-supported";
    case CounterDrop::denied: return "denied";
    case CounterDrop::no_resources: return "no-resources";
    case CounterDrop::other: break;
  }
  return "other";
}

std::optional<ScaledCount> scale_multiplexed(std::uint64_t raw, std::uint64_t time_enabled, std::uint64_t time_running) {
  if (time_running == 0 || time_enabled == 0) return std::nullopt;
  if (time_running >= time_enabled) return ScaledCount{static_cast<double>(raw), 1.0};
  double fraction = static_cast<double>(time_running) / static_cast<double>(time_enabled);
  return ScaledCount{static_cast<double>(raw) / fraction, fraction};
}

std::optional<GroupRead> parse_group_read(std::span<const std::uint64_t> words, std::size_t expected_events) {
  if (words.size() < 3 || words[0] != expected_events || words.size() < 3 + expected_events) return std::nullopt;
  GroupRead r;
  r.time_enabled = words[1];
  r.time_running = words[2];
  r.values.assign(words.begin() + 3, words.begin() + 3 + static_cast<std::ptrdiff_t>(expected_events));
  return r;
}

std::pair<CounterDrop, std::string> explain_perf_open_error(int err, bool hardware_event, const CounterOptions& opt,
                                                            std::optional<int> paranoid) {
  std::string e = energy_impl::errno_text(err);
  switch (err) {
    case ENOENT:
    case EOPNOTSUPP:
    case ENODEV:
      return {CounterDrop::not_supported,
              hardware_event ? fmt::format("not supported by this PMU or VM ({}): the kernel exposes no hardware "
                                           "counter for it here (hypervisors often do not virtualise the PMU)", e)
                             : fmt::format("not supported by this kernel ({})", e)};
    case EINVAL:
      return {CounterDrop::not_supported,
              fmt::format("not supported by this PMU or VM ({}): the kernel rejected the encoding or its modifiers", e)};
    case EACCES:
    case EPERM: {
      std::string level = paranoid ? describe_perf_event_paranoid(*paranoid) : std::string("unreadable");
      std::string need;
      if (opt.pid < 0) need = "CPU-wide counting needs perf_event_paranoid <= 0";
      else if (opt.count_kernel) need = "counting the kernel needs perf_event_paranoid <= 1 (or count user space only)";
      else need = "user-space counting of own processes needs perf_event_paranoid <= 2";
      return {CounterDrop::denied,
              fmt::format("denied ({}): perf_event_paranoid is {}; {}: `sudo sysctl kernel.perf_event_paranoid=1`, "
                          "or run with CAP_PERFMON (Linux 5.8+) or as root",
                          e, level, need)};
    }
    case EBUSY:
      return {CounterDrop::no_resources,
              fmt::format("PMU busy ({}): another user holds it exclusively (e.g. the NMI watchdog: "
                          "`sudo sysctl kernel.nmi_watchdog=0`)", e)};
    case EMFILE:
    case ENFILE:
      return {CounterDrop::no_resources, fmt::format("out of file descriptors ({})", e)};
    case ENOSPC:
      return {CounterDrop::no_resources, fmt::format("no free counter or breakpoint slot ({})", e)};
    case ESRCH:
      return {CounterDrop::other, fmt::format("the target process no longer exists ({})", e)};
    default: break;
  }
  return {CounterDrop::other, fmt::format("perf_event_open failed: {}", e)};
}

const std::vector<std::string>& default_counter_events() {
  static const std::vector<std::string> names = {"cycles",        "instructions", "ref-cycles", "cache-misses",
                                                 "branch-misses", "perf::TASK-CLOCK"};
  return names;
}

const std::string& pfm_init_error() {
  static const std::string error = [] {
    int ret = pfm_initialize();
    return ret == PFM_SUCCESS ? std::string() : std::string("pfm_initialize failed: ") + pfm_strerror(ret);
  }();
  return error;
}

CounterGroup::CounterGroup(std::vector<std::string> event_names, CounterOptions options) : options_(std::move(options)) {
  std::optional<int> paranoid = read_perf_event_paranoid(options_.proc_root);
  events_.reserve(event_names.size());
  group_of_.assign(event_names.size(), -1);
  raw_.assign(event_names.size(), 0);
  for (std::size_t i = 0; i < event_names.size(); ++i) {
    CounterEvent ev;
    ev.name = event_names[i];
    perf_event_attr attr;
    if (!encode(ev.name, options_, attr, ev)) {
      events_.push_back(std::move(ev));
      continue;
    }
    auto try_open = [&](int group_fd) {
      attr.disabled = group_fd < 0 ? 1 : 0;  // the leader gates the group
      attr.enable_on_exec = (group_fd < 0 && options_.enable_on_exec) ? 1 : 0;
      return sys_perf_event_open(&attr, options_.pid, -1, group_fd, PERF_FLAG_FD_CLOEXEC);
    };
    int fd = -1;
    int err = 0;
    if (!groups_.empty()) {
      fd = try_open(groups_.front().leader_fd);
      if (fd >= 0) {
        groups_.front().fds.push_back(fd);
        groups_.front().members.push_back(i);
        group_of_[i] = 0;
      } else {
        err = errno;
      }
    }
    if (fd < 0) {
      // No group yet, or the kernel would not add this event to it (e.g. a PMU it cannot share):
      // open it as a leader of its own.
      fd = try_open(-1);
      if (fd >= 0) {
        Group g;
        g.leader_fd = fd;
        g.fds.push_back(fd);
        g.members.push_back(i);
        groups_.push_back(std::move(g));
        group_of_[i] = static_cast<int>(groups_.size() - 1);
      } else {
        err = errno;
      }
    }
    if (fd >= 0) {
      ev.opened = true;
    } else {
      auto [drop, why] = explain_perf_open_error(err, is_hardware(attr.type), options_, paranoid);
      ev.drop = drop;
      ev.reason = std::move(why);
    }
    events_.push_back(std::move(ev));
  }
  for (auto& g : groups_) g.buffer.assign(3 + g.members.size(), 0);
}

CounterGroup::~CounterGroup() {
  for (auto& g : groups_)
    for (int fd : g.fds) ::close(fd);
}

std::size_t CounterGroup::opened_count() const {
  std::size_t n = 0;
  for (const auto& e : events_) n += e.opened ? 1 : 0;
  return n;
}

void CounterGroup::start() {
  for (auto& g : groups_) {
    ::ioctl(g.leader_fd, PERF_EVENT_IOC_RESET, PERF_IOC_FLAG_GROUP);
    ::ioctl(g.leader_fd, PERF_EVENT_IOC_ENABLE, PERF_IOC_FLAG_GROUP);
  }
}

void CounterGroup::stop() {
  for (auto& g : groups_) ::ioctl(g.leader_fd, PERF_EVENT_IOC_DISABLE, PERF_IOC_FLAG_GROUP);
  for (auto& g : groups_) {
    ssize_t want = static_cast<ssize_t>(g.buffer.size() * sizeof(std::uint64_t));
    ssize_t got = ::read(g.leader_fd, g.buffer.data(), static_cast<std::size_t>(want));
    auto parsed = got == want ? parse_group_read(g.buffer, g.members.size()) : std::nullopt;
    if (!parsed) {
      g.enabled = g.running = 0;
      continue;
    }
    // RESET zeroes the counts but not the times, which only advance while enabled: the interval's
    // times are the growth since the previous stop.
    g.enabled = parsed->time_enabled - g.enabled_before;
    g.running = parsed->time_running - g.running_before;
    g.enabled_before = parsed->time_enabled;
    g.running_before = parsed->time_running;
    for (std::size_t k = 0; k < g.members.size(); ++k) raw_[g.members[k]] = parsed->values[k];
  }
  stopped_once_ = true;
}

std::optional<ScaledCount> CounterGroup::value(std::size_t i) const {
  if (i >= events_.size() || group_of_[i] < 0 || !stopped_once_) return std::nullopt;
  const Group& g = groups_[static_cast<std::size_t>(group_of_[i])];
  return scale_multiplexed(raw_[i], g.enabled, g.running);
}

std::optional<ScaledCount> CounterGroup::value(std::string_view name) const {
  for (std::size_t i = 0; i < events_.size(); ++i)
    if (events_[i].name == name) return value(i);
  return std::nullopt;
}

std::vector<Measurement> CounterGroup::read() const {
  std::vector<Measurement> out;
  out.reserve(events_.size());
  for (std::size_t i = 0; i < events_.size(); ++i) {
    const CounterEvent& ev = events_[i];
    std::string unit = ev.unit.empty() ? "events" : ev.unit;
    if (!ev.opened) {
      out.push_back(Measurement::unavailable(ev.name, unit, "perf:" + ev.name + " " + ev.reason));
      continue;
    }
    auto v = value(i);
    if (!v) {
      out.push_back(Measurement::unavailable(
          ev.name, unit,
          stopped_once_ ? "perf:" + ev.name + " opened but never scheduled on the PMU during the interval "
                                              "(counters taken by other users, or the group needs more counters than the PMU has)"
                        : "perf:" + ev.name + " not read yet (stop() was not called)"));
      continue;
    }
    std::string detail = "perf:" + ev.name;
    if (v->running_fraction < 1.0)
      detail += fmt::format(" (multiplexed: ran {:.1f}% of the interval, scaled)", 100.0 * v->running_fraction);
    Measurement m{ev.name, v->value, unit, Provenance::measured(detail)};
    m.running_fraction = v->running_fraction;
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace bap
