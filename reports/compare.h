#pragma once
// bapbench compare: decode costs of `tables` runs (two machines, or before/after a change), cell by cell,
// with a ratio B/A, its 95 % confidence interval from the per-repetition samples, and a verdict.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/compare_state.h"
#include "reports/compare_stats.h"
#include "reports/csv.h"

namespace bap::report {

// When a ratio is divided by the machine-speed probe's ratio of the same clip and meter (both runs time
// `speed-probe` beside the decodes): `automatic` where both runs ran on one CPU type (between CPUs the
// probe would divide away the very difference asked about), `always`, or `never`.
enum class ProbeAdjust { automatic, always, never };

struct CompareOptions {
  double threshold = 0.03;   // noise floor: a verdict other than `same` needs |shift| above it
  double confidence = 0.95;
  ProbeAdjust adjust = ProbeAdjust::automatic;
  // `tables` runs of one binary on this machine, none of them compared here ("A/A" runs): each cell's
  // interval is widened by the spread between their medians (between_run_half_width), the shift between
  // runs that no run's own samples show. Empty: the intervals come from the compared runs alone.
  std::vector<std::filesystem::path> noise_runs;
};

// One clip × codec × measure of one rate folder, run B against run A.
struct CompareCell {
  std::string folder, clip, motion, codec, measure, unit, meter;
  std::string run_b;                      // the B run folder (a compare of N runs has N − 1 per cell)
  std::size_t n_a = 0, n_b = 0;           // samples; 0 when a side has medians only (no samples.csv)
  std::optional<double> median_a, median_b;
  std::optional<double> ratio;            // Hodges–Lehmann B/A with samples; median B / median A without
  std::optional<double> median_ratio;     // median B / median A
  std::optional<double> ci_low, ci_high, p_value;
  std::size_t rounds_a = 0, rounds_b = 0;  // decode rounds each side pooled, when both have ≥ 2 (widens the CI)
  // The speed probe's Hodges–Lehmann ratio in the same clip and meter, and this cell's ratio divided by
  // it, with an interval that combines both (log half-widths in quadrature); empty when not adjusted.
  std::optional<double> probe_ratio, adjusted_ratio, adjusted_ci_low, adjusted_ci_high;
  std::string basis;                      // what the verdict judged: "adjusted" or "raw"
  // With noise runs: how many held this cell, and the factor exp(half-width) the judged interval was
  // widened by (in quadrature); empty when not widened.
  std::size_t noise_runs = 0;
  std::optional<double> noise_factor;
  // The machine's recorded state of this cell in each run (samples.csv's state columns, the mean per signal),
  // and the signals in which the two differ: then the verdict is unknown, and the note names them.
  CellState state_a, state_b;
  std::vector<std::string> state_differs;
  Verdict verdict = Verdict::unknown;     // `state` for the speed probe's rows: the machine, not judged
  std::string note;                       // why unknown, converted units, differing QCPs or meters
};

struct Comparison {
  std::string run_a;
  std::vector<std::string> runs_b;
  double threshold = 0.03, confidence = 0.95;
  std::string adjust;                     // "automatic", "always" or "never"
  std::vector<std::string> noise_runs;    // CompareOptions::noise_runs, as given
  std::vector<std::string> notes;         // commits, CPUs, what was left out, old formats
  nlohmann::json state_sources;           // A's machine.json "machine_state" signals (null when it has none)
  std::vector<CompareCell> cells;

  CsvTable table() const;                 // compare.csv
  nlohmann::json json() const;
  std::string markdown() const;
  std::string text() const;               // for the terminal
};

// Reads each run folder (machine.json, then <folder>/samples.csv, or <folder>/table2.csv's medians for runs
// made before samples.csv existed) and compares every later run with the first on the cells both hold.
// TSC ticks are converted to ns with each run's tsc_hz, never divided across machines. Where the speed
// probe adjusts (options.adjust), each verdict judges the adjusted ratio and its interval.
// With options.noise_runs, every interval is first widened by those runs' between-run spread of the cell.
// Throws UsageError when a clip both runs hold has different data (hashes), when the noise runs are fewer
// than 2, of more than one commit, of another CPU type, or among the compared runs; InputError on
// malformed files.
Comparison compare_runs(const std::vector<std::filesystem::path>& runs, const CompareOptions& options = {});

}  // namespace bap::report
