// bapbench measure: a small `perf stat` on the same CounterGroup the harness uses.
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>

#include "bench/cli/command.h"
#include "base/error.h"
#include "energy/counters.h"
#include "energy/run_counted.h"

namespace bap::cli {
namespace {

struct MeasureArgs {
  std::string events = "cycles,instructions,perf::TASK-CLOCK";
  bool kernel = false;
  bool json = false;
  int repeat = 1;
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

struct Stats {
  double mean = 0, sd = 0;
  std::size_t n = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  if (v.size() > 1) {
    double q = 0;
    for (double x : v) q += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(q / static_cast<double>(v.size() - 1));
  }
  return s;
}

void run_measure(const MeasureArgs& a) {
  auto events = split(a.events);
  if (events.empty()) throw UsageError("measure: --events is empty");
  // Names libpfm4 does not know are typos: all of them is a usage error, some of them a note.
  std::vector<std::string> unknown;
  {
    CounterGroup probe(events);
    for (const auto& e : probe.events())
      if (e.drop == CounterDrop::unknown_name) unknown.push_back(e.name);
  }
  if (unknown.size() == events.size())
    throw UsageError(fmt::format("measure: no known event in --events {} (see bapbench meters)", a.events));
  CounterOptions opt;
  opt.count_kernel = a.kernel;
  std::vector<CountedRun> runs;
  int status = 0;
  for (int r = 0; r < a.repeat; ++r) {
    runs.push_back(run_counted(a.command, events, opt));
    if (status == 0) status = runs.back().exit_code;  // the first failure is the one returned
  }
  const CountedRun& first = runs.front();
  std::vector<double> walls;
  for (const auto& r : runs) walls.push_back(r.wall_s);
  const Stats wall = stats(walls);
  auto values = [&](std::size_t i) {
    std::vector<double> v;
    for (const auto& r : runs)
      if (i < r.counts.size() && r.counts[i].value) v.push_back(*r.counts[i].value);
    return v;
  };
  if (a.json) {
    nlohmann::json counts = nlohmann::json::array();
    for (std::size_t i = 0; i < first.counts.size(); ++i) {
      const auto& m = first.counts[i];
      const auto v = values(i);
      const Stats st = stats(v);
      counts.push_back({{"event", m.name},
                        {"value", v.empty() ? nlohmann::json(nullptr) : nlohmann::json(st.mean)},
                        {"values", v},
                        {"stddev", v.size() > 1 ? nlohmann::json(st.sd) : nlohmann::json(nullptr)},
                        {"unit", m.unit},
                        {"running_fraction", m.running_fraction},
                        {"source", m.provenance.label()}});
    }
    nlohmann::json exits = nlohmann::json::array();
    for (const auto& r : runs) exits.push_back(r.exit_code);
    nlohmann::json j = {{"command", a.command}, {"exit_code", status}, {"exit_codes", exits}, {"repeat", a.repeat},
                        {"wall_s", wall.mean}, {"wall_s_stddev", runs.size() > 1 ? nlohmann::json(wall.sd) : nlohmann::json(nullptr)},
                        {"counts", counts}, {"notes", first.notes}, {"unknown_events", unknown}};
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print(stderr, "\n counters for '{}' (exit code {}{}):\n\n", fmt::join(a.command, " "), status,
               a.repeat > 1 ? fmt::format(", {} runs: mean ± sd", a.repeat) : "");
    for (std::size_t i = 0; i < first.counts.size(); ++i) {
      const auto& m = first.counts[i];
      const auto v = values(i);
      if (!v.empty()) {
        const Stats st = stats(v);
        std::string extra = v.size() > 1 ? fmt::format("± {:.2f}%", st.mean != 0 ? 100 * st.sd / st.mean : 0.0) : "";
        if (m.running_fraction < 1) extra += fmt::format(" (scaled, ran {:.1f}%)", 100 * m.running_fraction);
        fmt::print(stderr, " {:>20.0f} {:<16} {:<20} {}\n", st.mean, m.unit, m.name, extra);
      } else {
        fmt::print(stderr, " {:>20} {:<16} {:<20} {}\n", "unavailable", m.unit, m.name, m.provenance.detail);
      }
    }
    fmt::print(stderr, "\n {:>20.6f} s wall (steady_clock){}\n", wall.mean,
               runs.size() > 1 ? fmt::format(" ± {:.2f}%", wall.mean > 0 ? 100 * wall.sd / wall.mean : 0.0) : "");
    for (const auto& n : first.notes) fmt::print(stderr, " note: {}\n", n);
    for (const auto& u : unknown) fmt::print(stderr, " note: unknown event '{}' skipped\n", u);
  }
  set_exit_code(status);  // the command's own exit status, like perf stat
}

const Registration reg(
    "measure", "run a command under perf_event counters (a small perf stat): measure --events cycles,instructions -- CMD; "
    "exits with the command's status",
    [](CLI::App& sub) {
      auto a = std::make_shared<MeasureArgs>();
      sub.add_option("-e,--events", a->events, "comma-separated events (perf generic names, libpfm4 names)")
          ->type_name("LIST")
          ->capture_default_str();
      sub.add_flag("--kernel", a->kernel, "count kernel mode too (needs perf_event_paranoid <= 1)");
      sub.add_flag("--json", a->json, "print the counts as JSON on stdout");
      sub.add_option("-r,--repeat", a->repeat, "run the command N times; print mean and spread")
          ->check(positive())
          ->capture_default_str();
      sub.add_option("command", a->command, "the command and its arguments, after --")->type_name("CMD")->required();
      sub.callback([a] { run_measure(*a); });
    },
    81);

}  // namespace
}  // namespace bap::cli
