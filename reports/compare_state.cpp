#include "reports/compare_state.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace bap::report {
namespace {

// How far apart two runs' means of a signal may lie and still count as one state. Chosen against what the
// signals do on this project's 2-CPU VM: one busy loop beside a run adds one running task (1.0 -> 2.0) and,
// after a minute, one to the load average; idle runs back to back stay within a few tenths of a task, and
// their steal within a fraction of a percent. Running tasks and load count absolutely, however crowded the
// machine: tried with a factor of 1.25 as well, two runs at 16.5 and 20 running tasks (other builds) then
// counted as one state, and claimed bounded-rans 0.92x `faster` for a change that did not touch it.
struct Rule {
  const char* signal;
  const char* name;
  double apart;     // absolute difference that counts (relative rules: a fraction of the smaller value)
  double factor;    // and the larger at least this many times the smaller (0: no such condition)
  bool relative;
};
constexpr Rule kRules[] = {
    {"steal_pct", "steal %", 2.0, 0, false},
    {"running_tasks", "running tasks", 0.5, 0, false},
    {"load_1min", "1-minute load average", 0.75, 0, false},
    {"cpu_mhz", "CPU MHz", 0.03, 0, true},
    {"involuntary_switches", "involuntary switches per sample", 0.1, 2, false},
    {"context_switches", "context switches per sample", 0.1, 2, false},
    {"cpu_migrations", "CPU migrations per sample", 0.05, 2, false},
};

const Rule* rule_of(const std::string& signal) {
  for (const Rule& r : kRules)
    if (signal == r.signal) return &r;
  return nullptr;
}

}  // namespace

CellState summarize_state(const std::map<std::string, std::vector<double>>& per_signal) {
  CellState s;
  for (const auto& [signal, values] : per_signal) {
    if (values.empty()) continue;
    double sum = 0;
    for (double v : values) sum += v;
    s[signal] = sum / static_cast<double>(values.size());
  }
  return s;
}

std::string StateDifference::text() const {
  const Rule* r = rule_of(signal);
  const char* name = r ? r->name : signal.c_str();
  return fmt::format("{} {:.3g} in A, {:.3g} in B", name, a, b);
}

std::vector<StateDifference> state_differences(const CellState& a, const CellState& b) {
  std::vector<StateDifference> out;
  for (const Rule& r : kRules) {
    auto ia = a.find(r.signal), ib = b.find(r.signal);
    if (ia == a.end() || ib == b.end()) continue;
    const double x = ia->second, y = ib->second;
    const double lo = std::min(x, y), hi = std::max(x, y);
    bool differs = r.relative ? lo > 0 && hi / lo - 1 >= r.apart : hi - lo >= r.apart;
    if (differs && r.factor > 0) differs = hi >= r.factor * lo;
    if (differs) out.push_back({r.signal, x, y});
  }
  return out;
}

}  // namespace bap::report
