#pragma once
// The machine-state rule of `bapbench compare`: a cell whose two runs were timed in different machine states
// (steal, running tasks, load average, frequency, the timed thread's switches) gets no verdict, since a
// shift between them may be the machine's. Each run's state of a cell is the mean of its samples' values
// (samples.csv's state columns, energy/machine_state.h).
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace bap::report {

// Per signal (samples.csv column), the mean over the cell's samples that hold it.
using CellState = std::map<std::string, double>;
CellState summarize_state(const std::map<std::string, std::vector<double>>& per_signal);

struct StateDifference {
  std::string signal;  // samples.csv column: "running_tasks"
  double a = 0, b = 0;
  std::string text() const;  // "running tasks 1.02 in A, 2.01 in B (mean; differ by ≥ 0.5)"
};

// The signals in which the two states differ beyond what runs in one state show, by these rules:
// steal >= 2 percentage points apart; running tasks >= 0.5 and the 1-minute load average >= 0.75 apart;
// CPU frequency >= 3 % apart; involuntary or all context switches
// per sample >= 0.1 apart and the larger at least twice the smaller; CPU migrations per sample >= 0.05
// apart and twice. A signal one side lacks is not compared.
std::vector<StateDifference> state_differences(const CellState& a, const CellState& b);

}  // namespace bap::report
