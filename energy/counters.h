#pragma once
// Hardware and software event counters: perf_event_open, with events encoded by libpfm4.
// One CounterGroup brackets an interval; start/stop cost two ioctls and one ioctl + one read() per group,
// cheap enough to wrap a single decode call.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "energy/measurement.h"

namespace bap {

struct CounterOptions {
  bool count_kernel = false;      // user space only by default: works at perf_event_paranoid 2
  bool count_hypervisor = false;
  int pid = 0;                    // 0: the calling thread; >0: that process (see run_counted.h)
  bool inherit = false;           // also count threads/children created after opening
  bool enable_on_exec = false;    // start counting when the target calls exec (no start() needed)
  std::filesystem::path proc_root = "/";  // where perf_event_paranoid is read (tests)
};

// Why an event was dropped.
enum class CounterDrop { none, unknown_name, invalid_spec, not_supported, denied, no_resources, other };
std::string_view to_string(CounterDrop drop);

struct CounterEvent {
  std::string name;       // as typed: "cycles", "perf::TASK-CLOCK", "RETIRED_INSTRUCTIONS"
  std::string encoding;   // libpfm4's canonical form, e.g. "perf::PERF_COUNT_HW_CPU_CYCLES:u=1:k=0:..."
  std::string unit;       // "cycles", "reference cycles", "instructions", "ns", "events"
  std::uint32_t type = 0; // perf_event_attr.type / config, for reports
  std::uint64_t config = 0;
  bool opened = false;
  CounterDrop drop = CounterDrop::none;
  std::string reason;     // why it was dropped (empty when opened)
};

struct ScaledCount {
  double value = 0;             // raw · enabled / running
  double running_fraction = 0;  // running / enabled
};
// Multiplex scaling. Empty when the counter never ran (running == 0): there is no estimate to give.
std::optional<ScaledCount> scale_multiplexed(std::uint64_t raw, std::uint64_t time_enabled, std::uint64_t time_running);

// A PERF_FORMAT_GROUP | TOTAL_TIME_ENABLED | TOTAL_TIME_RUNNING read: {nr, enabled, running, value[nr]}.
struct GroupRead {
  std::uint64_t time_enabled = 0, time_running = 0;
  std::vector<std::uint64_t> values;
};
// Empty when the words are too few or nr differs from expected_events.
std::optional<GroupRead> parse_group_read(std::span<const std::uint64_t> words, std::size_t expected_events);

// Classifies a perf_event_open errno and says what to change. `paranoid` is the current
// perf_event_paranoid (empty when unreadable).
std::pair<CounterDrop, std::string> explain_perf_open_error(int err, bool hardware_event, const CounterOptions& options,
                                                            std::optional<int> paranoid);

// The events `bapbench meters` probes and the harness asks for by default.
const std::vector<std::string>& default_counter_events();

// libpfm4 is initialised once per process; empty on success, else why it failed.
const std::string& pfm_init_error();

class CounterGroup final : public Meter {
 public:
  // Encodes and opens every event; one that fails is dropped with its reason and the others stay.
  explicit CounterGroup(std::vector<std::string> event_names, CounterOptions options = {});
  ~CounterGroup() override;
  CounterGroup(const CounterGroup&) = delete;
  CounterGroup& operator=(const CounterGroup&) = delete;

  std::string name() const override { return "perf"; }
  const std::vector<CounterEvent>& events() const { return events_; }
  std::size_t opened_count() const;
  // The groups actually opened: usually one; an event the kernel would not add to the first
  // group is opened as its own group (and is then multiplexed separately).
  std::size_t group_count() const { return groups_.size(); }

  void start() override;  // reset + enable every group
  void stop() override;   // disable + one read per group; the interval's counts are kept
  // One Measurement per requested event, in order: measured (scaled, with running fraction) or unavailable.
  std::vector<Measurement> read() const override;
  // Typed access after stop(); empty when the event was dropped or never scheduled.
  std::optional<ScaledCount> value(std::size_t event_index) const;
  std::optional<ScaledCount> value(std::string_view event_name) const;

 private:
  struct Group {
    int leader_fd = -1;
    std::vector<int> fds;                // leader first
    std::vector<std::size_t> members;    // event indices, in group order
    std::vector<std::uint64_t> buffer;   // read() target: 3 + members
    std::uint64_t enabled_before = 0, running_before = 0;  // cumulative times at the previous stop
    std::uint64_t enabled = 0, running = 0;                // this interval
  };
  std::vector<CounterEvent> events_;
  std::vector<Group> groups_;
  std::vector<std::uint64_t> raw_;       // per event, this interval
  std::vector<int> group_of_;            // per event, -1 when dropped
  CounterOptions options_;
  bool stopped_once_ = false;
};

}  // namespace bap
