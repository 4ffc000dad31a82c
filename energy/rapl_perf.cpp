// RAPL through the perf power PMU.
#include <fmt/format.h>
#include <linux/perf_event.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "energy/clock.h"
#include "energy/impl/sysfs.h"
#include "energy/machine.h"
#include "energy/rapl.h"

namespace bap {
namespace {
using energy_impl::errno_text;
using energy_impl::read_small_file;

// "event=0x02" (the only term the power PMU uses) -> 0x02.
std::optional<std::uint64_t> parse_event_config(const std::string& text) {
  const std::string key = "event=";
  if (text.rfind(key, 0) != 0 || text.find(',') != std::string::npos) return std::nullopt;
  std::string v = text.substr(key.size());
  char* end = nullptr;
  errno = 0;
  unsigned long long x = std::strtoull(v.c_str(), &end, 0);
  if (errno != 0 || v.empty() || end != v.c_str() + v.size()) return std::nullopt;
  return x;
}

// Domain names that match the powercap reader's.
std::string domain_for(const std::string& event, std::size_t package) {
  std::string pkg = "package-" + std::to_string(package);
  if (event == "energy-pkg") return pkg;
  if (event == "energy-cores") return pkg + ":core";
  if (event == "energy-ram") return pkg + ":dram";
  if (event == "energy-gpu") return pkg + ":uncore";
  if (event == "energy-psys") return "psys";
  return pkg + ":" + event;
}

class SyscallCounter final : public RawCounter {
 public:
  explicit SyscallCounter(int fd) : fd_(fd) {}
  ~SyscallCounter() override { ::close(fd_); }
  std::optional<std::uint64_t> read() const override {
    std::uint64_t v = 0;
    if (::read(fd_, &v, sizeof v) != static_cast<ssize_t>(sizeof v)) return std::nullopt;
    return v;
  }

 private:
  int fd_;
};

class PerfPowerReader final : public RaplReader {
 public:
  PerfPowerReader(std::vector<RaplDomain> domains, std::vector<std::unique_ptr<RawCounter>> counters,
                  std::vector<std::pair<std::string, std::string>> skipped)
      : counters_(std::move(counters)) {
    domains_ = std::move(domains);
    skipped_ = std::move(skipped);
  }
  RaplSource source() const override { return RaplSource::perf; }
  RaplSample sample() const override {
    RaplSample s;
    s.raw.reserve(counters_.size());
    for (const auto& c : counters_) s.raw.push_back(c->read());
    s.t_ns = steady_now_ns();
    return s;
  }

 private:
  std::vector<std::unique_ptr<RawCounter>> counters_;
};
}  // namespace

std::optional<PerfPowerPmu> parse_perf_power_pmu(const std::filesystem::path& root, std::string& why_not) {
  auto dir = energy_impl::under_root(root, "/sys/bus/event_source/devices/power");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    why_not = fmt::format("{} absent (no RAPL perf PMU: kernel without it, or a VM without RAPL)", dir.string());
    return std::nullopt;
  }
  PerfPowerPmu pmu;
  auto type = read_small_file(dir / "type");
  auto type_v = type.ok() ? energy_impl::parse_u64(type.text) : std::nullopt;
  if (!type_v || *type_v > 0xFFFFFFFFu) {
    why_not = fmt::format("{}: unreadable or not a PMU type number", (dir / "type").string());
    return std::nullopt;
  }
  pmu.type = static_cast<std::uint32_t>(*type_v);
  auto mask = read_small_file(dir / "cpumask");
  pmu.cpus = mask.ok() ? energy_impl::parse_cpu_list(mask.text) : std::vector<int>{};
  if (pmu.cpus.empty()) {
    why_not = fmt::format("{}: unreadable or empty: no CPU to open the system-wide counters on", (dir / "cpumask").string());
    return std::nullopt;
  }
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir / "events", ec)) {
    std::string n = e.path().filename().string();
    if (n.find('.') == std::string::npos) names.push_back(n);
  }
  std::sort(names.begin(), names.end());
  for (const auto& n : names) {
    auto ev_dir = dir / "events";
    auto spec = read_small_file(ev_dir / n);
    auto scale = read_small_file(ev_dir / (n + ".scale"));
    auto unit = read_small_file(ev_dir / (n + ".unit"));
    auto config = spec.ok() ? parse_event_config(spec.text) : std::nullopt;
    double scale_v = -1;
    if (scale.ok())
      if (auto v = energy_impl::parse_double(scale.text)) scale_v = *v;
    if (!config) {
      pmu.skipped.push_back({n, fmt::format("{}: cannot parse '{}'", n, spec.text)});
      continue;
    }
    if (scale_v <= 0) {
      pmu.skipped.push_back({n, fmt::format("{}: {}.scale missing or not positive", n, n)});
      continue;
    }
    if (!unit.ok() || unit.text != "Joules") {
      pmu.skipped.push_back({n, fmt::format("{}: unit '{}' is not Joules", n, unit.text)});
      continue;
    }
    pmu.events.push_back({n, *config, scale_v, unit.text});
  }
  if (pmu.events.empty()) {
    why_not = fmt::format("{}: no usable energy event", (dir / "events").string());
    return std::nullopt;
  }
  return pmu;
}

PerfPowerOpener perf_power_syscall_opener(const std::filesystem::path& root) {
  return [root](std::uint32_t type, const PerfPowerEvent& ev, int cpu, std::string& why_not) -> std::unique_ptr<RawCounter> {
    perf_event_attr attr;
    std::memset(&attr, 0, sizeof attr);
    attr.size = sizeof attr;
    attr.type = type;
    attr.config = ev.config;
    int fd = static_cast<int>(::syscall(SYS_perf_event_open, &attr, -1, cpu, -1, PERF_FLAG_FD_CLOEXEC));
    if (fd >= 0) return std::make_unique<SyscallCounter>(fd);
    int err = errno;
    if (err == EACCES || err == EPERM) {
      auto p = read_perf_event_paranoid(root);
      why_not = fmt::format(
          "{} on cpu {}: {}: the power PMU is system-wide and needs perf_event_paranoid <= 0 (it is {}) or "
          "CAP_PERFMON/root: `sudo sysctl kernel.perf_event_paranoid=0`",
          ev.event, cpu, errno_text(err), p ? std::to_string(*p) : "unreadable");
    } else {
      why_not = fmt::format("{} on cpu {}: perf_event_open: {}", ev.event, cpu, errno_text(err));
    }
    return nullptr;
  };
}

RaplOpen open_perf_power_reader(const std::filesystem::path& root, PerfPowerOpener opener) {
  RaplOpen out;
  auto pmu = parse_perf_power_pmu(root, out.why_not);
  if (!pmu) return out;
  if (!opener) {
    if (root != "/") {
      out.why_not = fmt::format("power PMU parsed under {} ({} events), but counters are opened only on the real /",
                                root.string(), pmu->events.size());
      return out;
    }
    opener = perf_power_syscall_opener(root);
  }
  std::vector<RaplDomain> domains;
  std::vector<std::unique_ptr<RawCounter>> counters;
  std::vector<std::pair<std::string, std::string>> skipped;
  std::string first_error;
  for (std::size_t pkg = 0; pkg < pmu->cpus.size(); ++pkg) {
    for (const auto& ev : pmu->events) {
      if (ev.event == "energy-psys" && pkg > 0) continue;  // platform-wide: once
      std::string why;
      auto c = opener(pmu->type, ev, pmu->cpus[pkg], why);
      std::string name = domain_for(ev.event, pkg);
      if (!c) {
        if (first_error.empty()) first_error = why;
        skipped.push_back({name, why});
        continue;
      }
      RaplDomain d;
      d.name = name;
      d.id = fmt::format("{}@cpu{}", ev.event, pmu->cpus[pkg]);
      d.joules_per_unit = ev.scale;
      d.wrap_modulus = 0;  // the kernel accumulates the 32-bit MSR into a 64-bit count
      domains.push_back(std::move(d));
      counters.push_back(std::move(c));
    }
  }
  for (const auto& [event, why] : pmu->skipped) skipped.push_back({domain_for(event, 0), why});
  if (domains.empty()) {
    out.why_not = first_error.empty() ? "no power PMU event could be opened" : first_error;
    return out;
  }
  out.reader = std::make_unique<PerfPowerReader>(std::move(domains), std::move(counters), std::move(skipped));
  return out;
}

}  // namespace bap
