#pragma once
// The perf "power" PMU (/sys/bus/event_source/devices/power): system-wide RAPL counters read through
// perf_event_open on one CPU per package, with the scale and unit from sysfs.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace bap {

struct PerfPowerEvent {
  std::string event;   // "energy-pkg"
  std::uint64_t config = 0;  // from events/<event>: "event=0x02"
  double scale = 0;    // events/<event>.scale: joules per count
  std::string unit;    // events/<event>.unit: "Joules"
};

struct PerfPowerPmu {
  std::uint32_t type = 0;       // perf_event_attr.type (power/type)
  std::vector<int> cpus;        // power/cpumask: one CPU per package
  std::vector<PerfPowerEvent> events;
  std::vector<std::pair<std::string, std::string>> skipped;  // events that could not be parsed: {event, reason}
};

// Parses the PMU under <root>/sys/bus/event_source/devices/power; empty with `why_not` set when absent or malformed.
std::optional<PerfPowerPmu> parse_perf_power_pmu(const std::filesystem::path& root, std::string& why_not);

// One opened counter. read() returns the raw 64-bit count, or empty on failure.
class RawCounter {
 public:
  virtual ~RawCounter() = default;
  virtual std::optional<std::uint64_t> read() const = 0;
};
// Opens `event` of PMU `type` on `cpu`; null with why_not set on failure.
using PerfPowerOpener = std::function<std::unique_ptr<RawCounter>(std::uint32_t type, const PerfPowerEvent& event,
                                                                  int cpu, std::string& why_not)>;
// The real opener: perf_event_open(pid = -1, cpu). Explains EACCES with the perf_event_paranoid value of `root`.
PerfPowerOpener perf_power_syscall_opener(const std::filesystem::path& root = "/");

}  // namespace bap
