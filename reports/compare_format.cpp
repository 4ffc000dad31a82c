#include "reports/compare.h"

#include <fmt/format.h>

#include <cmath>

namespace bap::report {

namespace {

std::string fmt_opt(const std::optional<double>& v, int precision = 4) {
  return v ? format_number(*v, precision) : std::string("n/a");
}

std::string fmt_cost(const std::optional<double>& v) {
  if (!v) return "n/a";
  return std::fabs(*v) >= 100 ? fmt::format("{:.0f}", *v) : fmt::format("{:.4g}", *v);
}

}  // namespace

CsvTable Comparison::table() const {
  CsvTable t({"folder", "clip", "motion", "codec", "measure", "unit", "meter", "n_a", "n_b", "median_a", "median_b",
              "median_ratio", "ratio", "ratio_ci_low", "ratio_ci_high", "p_value", "rounds_a", "rounds_b", "probe_ratio", "adjusted_ratio",
              "adjusted_ci_low", "adjusted_ci_high", "basis", "noise_runs", "noise_factor", "verdict", "note", "run_a", "run_b"});
  for (const auto& c : cells) {
    t.cell(c.folder).cell(c.clip).cell(c.motion).cell(c.codec).cell(c.measure).cell(c.unit).cell(c.meter);
    t.cell_int(static_cast<long long>(c.n_a)).cell_int(static_cast<long long>(c.n_b));
    t.cell(c.median_a, 4).cell(c.median_b, 4).cell(c.median_ratio, 6).cell(c.ratio, 6).cell(c.ci_low, 6).cell(c.ci_high, 6).cell(c.p_value, 6);
    t.cell_int(static_cast<long long>(c.rounds_a)).cell_int(static_cast<long long>(c.rounds_b));
    t.cell(c.probe_ratio, 6).cell(c.adjusted_ratio, 6).cell(c.adjusted_ci_low, 6).cell(c.adjusted_ci_high, 6).cell(c.basis);
    t.cell_int(static_cast<long long>(c.noise_runs)).cell(c.noise_factor, 6);
    t.cell(std::string(to_string(c.verdict))).cell(c.note).cell(run_a).cell(c.run_b);
    t.end_row();
  }
  return t;
}

nlohmann::json Comparison::json() const {
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) -> json { return v ? json(*v) : json(nullptr); };
  json cj = json::array();
  for (const auto& c : cells)
    cj.push_back({{"folder", c.folder}, {"clip", c.clip}, {"motion", c.motion}, {"codec", c.codec},
                  {"measure", c.measure}, {"unit", c.unit}, {"meter", c.meter}, {"n_a", c.n_a}, {"n_b", c.n_b},
                  {"median_a", opt(c.median_a)}, {"median_b", opt(c.median_b)}, {"median_ratio", opt(c.median_ratio)}, {"ratio", opt(c.ratio)},
                  {"ratio_ci_low", opt(c.ci_low)}, {"ratio_ci_high", opt(c.ci_high)}, {"p_value", opt(c.p_value)},
                  {"rounds_a", c.rounds_a}, {"rounds_b", c.rounds_b}, {"probe_ratio", opt(c.probe_ratio)}, {"adjusted_ratio", opt(c.adjusted_ratio)},
                  {"adjusted_ci_low", opt(c.adjusted_ci_low)}, {"adjusted_ci_high", opt(c.adjusted_ci_high)}, {"basis", c.basis},
                  {"noise_runs", c.noise_runs}, {"noise_factor", opt(c.noise_factor)},
                  {"state_a", c.state_a}, {"state_b", c.state_b}, {"state_differs", c.state_differs},
                  {"verdict", std::string(to_string(c.verdict))}, {"note", c.note}, {"run_b", c.run_b}});
  return {{"run_a", run_a},
          {"runs_b", runs_b},
          {"threshold", threshold},
          {"confidence", confidence},
          {"adjust", adjust},
          {"noise_runs", noise_runs},
          {"method", "Mann-Whitney U test (two-sided) and Hodges-Lehmann/Moses interval on log values; "
                     "ratio = Hodges-Lehmann B/A (median of all pairwise ratios); median_ratio = median B / median A; "
                     "adjusted_ratio = ratio / the speed probe's ratio (same clip and meter), its interval from both "
                     "(log half-widths in quadrature); basis says which the verdict judged; where both runs timed decodes in "
                     "rounds, the intervals add the Student-t half-width of the rounds' log medians in quadrature; with noise_runs "
                     "(runs of one binary), also t(K-1) * sqrt(2) * the standard deviation of their log medians of the cell "
                     "(noise_factor = exp of it)"},
          {"state_sources", state_sources},
          {"state_rule", "state_a/state_b: each run's mean over the cell's samples of samples.csv's machine-state columns; "
                         "a cell whose runs differ in one (state_differs) is unknown: steal >= 2 points, running tasks "
                         ">= 0.5, load average >= 0.75, CPU MHz >= 3 %, switches per sample >= 0.1 and 2x, migrations "
                         ">= 0.05 and 2x apart. The speed probe's rows have verdict `state`: the machine, not judged"},
          {"notes", notes},
          {"cells", cj}};
}

std::string Comparison::markdown() const {
  std::string o = fmt::format("# compare: B / A, A = `{}`\n\n", run_a);
  o += fmt::format("Verdict `faster`/`slower` only when the whole {:.0f} % interval lies beyond the {:.1f} % noise "
                   "floor; ratio = Hodges–Lehmann B/A (the median of all pairwise ratios b/a), whose interval it is; "
                   "adjusted = ratio / the speed probe's ratio (same clip and meter), which the verdict judges where "
                   "given.\n\n",
                   confidence * 100, threshold * 100);
  if (!noise_runs.empty())
    o += "Each interval is widened first by the between-run spread of the noise runs (`between runs`: the factor "
         "exp(t · √2 · sd) applied on the log scale, in quadrature).\n\n";
  for (const auto& n : notes) o += "- " + n + "\n";
  if (!notes.empty()) o += "\n";
  const bool aa = !noise_runs.empty();
  o += "| folder | motion | codec | measure | unit | n A/B | median A | median B | ratio | 95 % CI | p | probe | adjusted "
       "| adjusted 95 % CI |";
  o += aa ? " between runs | verdict | note |\n" : " verdict | note |\n";
  o += aa ? "|---|---|---|---|---|---:|---:|---:|---:|---|---:|---:|---:|---|---:|---|---|\n"
          : "|---|---|---|---|---|---:|---:|---:|---:|---|---:|---:|---:|---|---|---|\n";
  for (const auto& c : cells) {
    o += fmt::format("| {} | {} | {} | {} | {} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {} |", c.folder,
                     c.motion.empty() ? c.clip : c.motion, c.codec, c.measure, c.unit, c.n_a, c.n_b,
                     fmt_cost(c.median_a), fmt_cost(c.median_b), fmt_opt(c.ratio),
                     c.ci_low ? fmt::format("[{}, {}]", fmt_opt(c.ci_low), fmt_opt(c.ci_high)) : std::string("n/a"),
                     c.p_value ? fmt::format("{:.2g}", *c.p_value) : std::string("n/a"),
                     c.probe_ratio ? fmt_opt(c.probe_ratio) : std::string("–"),
                     c.adjusted_ratio ? fmt_opt(c.adjusted_ratio) : std::string("–"),
                     c.adjusted_ci_low ? fmt::format("[{}, {}]", fmt_opt(c.adjusted_ci_low), fmt_opt(c.adjusted_ci_high))
                                       : std::string("–"));
    if (aa) o += fmt::format(" {} |", c.noise_factor ? "×" + fmt_opt(c.noise_factor, 3) : std::string("–"));
    o += fmt::format(" {} | {} |\n", to_string(c.verdict), c.note);
  }
  return o;
}

std::string Comparison::text() const {
  std::string o;
  o += fmt::format("A = {}\n", run_a);
  for (const auto& b : runs_b) o += fmt::format("B = {}\n", b);
  for (const auto& n : notes) o += "note: " + n + "\n";
  auto interval = [](const std::optional<double>& lo, const std::optional<double>& hi) {
    return lo ? fmt::format("[{}, {}]", fmt_opt(lo, 3), fmt_opt(hi, 3)) : std::string("n/a");
  };
  o += fmt::format("{:<7} {:<13} {:<12} {:<30} {:>11} {:>11} {:>7} {:>15} {:>7} {:>15}  {}\n", "folder", "motion",
                   "codec", "measure", "median A", "median B", "ratio", "95% CI", "adj", "adj 95% CI", "verdict");
  for (const auto& c : cells)
    o += fmt::format("{:<7} {:<13} {:<12} {:<30} {:>11} {:>11} {:>7} {:>15} {:>7} {:>15}  {}\n", c.folder,
                     c.motion.empty() ? c.clip : c.motion, c.codec, c.measure, fmt_cost(c.median_a),
                     fmt_cost(c.median_b), fmt_opt(c.ratio, 3), interval(c.ci_low, c.ci_high),
                     c.adjusted_ratio ? fmt_opt(c.adjusted_ratio, 3) : std::string("-"),
                     c.adjusted_ratio ? interval(c.adjusted_ci_low, c.adjusted_ci_high) : std::string("-"),
                     to_string(c.verdict));
  return o;
}

}  // namespace bap::report
