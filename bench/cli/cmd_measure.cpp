// bapbench measure: a small `perf stat` on the same CounterGroup the harness uses.
#include <fmt/format.h>

#include <memory>
#include <nlohmann/json.hpp>

#include "bench/cli/command.h"
#include "codecs/common/error.h"
#include "energy/run_counted.h"

namespace bap::cli {
namespace {

struct MeasureArgs {
  std::string events = "cycles,instructions,perf::TASK-CLOCK";
  bool kernel = false;
  bool json = false;
  std::vector<std::string> command;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s + ",") {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  return out;
}

void run_measure(const MeasureArgs& a) {
  auto events = split(a.events);
  if (events.empty()) throw UsageError("measure: --events is empty");
  CounterOptions opt;
  opt.count_kernel = a.kernel;
  CountedRun run = run_counted(a.command, events, opt);
  if (a.json) {
    nlohmann::json counts = nlohmann::json::array();
    for (const auto& m : run.counts)
      counts.push_back({{"event", m.name},
                        {"value", m.value ? nlohmann::json(*m.value) : nlohmann::json(nullptr)},
                        {"unit", m.unit},
                        {"running_fraction", m.running_fraction},
                        {"source", m.provenance.label()}});
    nlohmann::json j = {{"command", a.command}, {"exit_code", run.exit_code}, {"wall_s", run.wall_s},
                        {"counts", counts}, {"notes", run.notes}};
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print(stderr, "\n counters for '{}' (exit code {}):\n\n", fmt::join(a.command, " "), run.exit_code);
    for (const auto& m : run.counts) {
      if (m.value)
        fmt::print(stderr, " {:>20.0f} {:<16} {:<20} {}\n", *m.value, m.unit, m.name,
                   m.running_fraction < 1 ? fmt::format("(scaled, ran {:.1f}%)", 100 * m.running_fraction) : "");
      else
        fmt::print(stderr, " {:>20} {:<16} {:<20} {}\n", "unavailable", m.unit, m.name, m.provenance.detail);
    }
    fmt::print(stderr, "\n {:>20.6f} s wall (steady_clock)\n", run.wall_s);
    for (const auto& n : run.notes) fmt::print(stderr, " note: {}\n", n);
  }
  if (run.exit_code != 0) set_exit_code(kExitFailure);
}

const Registration reg(
    "measure", "run a command under perf_event counters (a small perf stat): measure --events cycles,instructions -- CMD",
    [](CLI::App& sub) {
      auto a = std::make_shared<MeasureArgs>();
      sub.add_option("-e,--events", a->events, "comma-separated events (perf generic names, libpfm4 names)")
          ->capture_default_str();
      sub.add_flag("--kernel", a->kernel, "count kernel mode too (needs perf_event_paranoid <= 1)");
      sub.add_flag("--json", a->json, "print the counts as JSON on stdout");
      sub.add_option("command", a->command, "the command and its arguments, after --")->required();
      sub.callback([a] { run_measure(*a); });
    },
    81);

}  // namespace
}  // namespace bap::cli
