#include "reports/duet.h"

#include <fmt/format.h>

#include <cmath>

#include "base/atomic_file.h"
#include "reports/compare_state.h"

namespace bap::report {
namespace {

std::vector<double> log_ratios(const std::vector<double>& num, const std::vector<double>& den) {
  std::vector<double> d;
  for (std::size_t i = 0; i < std::min(num.size(), den.size()); ++i)
    if (num[i] > 0 && den[i] > 0 && std::isfinite(num[i]) && std::isfinite(den[i])) d.push_back(std::log(num[i] / den[i]));
  return d;
}

CellState mean_state(const std::vector<std::map<std::string, double>>& batches) {
  std::map<std::string, std::vector<double>> per;
  for (const auto& b : batches)
    for (const auto& [k, v] : b)
      if (std::isfinite(v)) per[k].push_back(v);
  return summarize_state(per);
}

nlohmann::json interval_json(const PairedInterval& p) {
  using nlohmann::json;
  return {{"rounds", p.rounds}, {"ratio", p.ratio}, {"mean_log", p.mean_log}, {"sd_log", p.sd_log},
          {"ci_low", p.ci_low ? json(*p.ci_low) : json(nullptr)}, {"ci_high", p.ci_high ? json(*p.ci_high) : json(nullptr)},
          {"p_value", p.p_value ? json(*p.p_value) : json(nullptr)}};
}

}  // namespace

DuetOutcome duet_outcome(const DuetInput& in) {
  DuetOutcome o;
  Comparison& c = o.comparison;
  c.run_a = in.run_a;
  c.runs_b = {in.run_b};
  c.threshold = in.threshold;
  c.confidence = in.confidence;
  c.adjust = "never";
  c.notes = in.notes;
  if (in.noise) c.noise_runs = {"A/A worker in the same rounds"};
  nlohmann::json series = nlohmann::json::array();
  const double default_floor = std::log1p(in.threshold);
  for (const auto& s : in.series) {
    CompareCell cell;
    cell.folder = s.folder;
    cell.clip = s.clip;
    cell.motion = s.motion;
    cell.codec = s.codec;
    cell.measure = s.measure;
    cell.unit = s.unit;
    cell.meter = s.meter;
    cell.run_b = in.run_b;
    const std::vector<double> d = log_ratios(s.b, s.a);
    cell.n_a = s.a.size();
    cell.n_b = s.b.size();
    cell.rounds_a = cell.rounds_b = d.size();
    if (!s.a.empty()) cell.median_a = median_of(s.a);
    if (!s.b.empty()) cell.median_b = median_of(s.b);
    if (cell.median_a && cell.median_b && *cell.median_a > 0) cell.median_ratio = *cell.median_b / *cell.median_a;
    const PairedInterval p = paired_interval(d, in.confidence);
    if (!d.empty()) cell.ratio = p.ratio;
    cell.ci_low = p.ci_low;
    cell.ci_high = p.ci_high;
    cell.p_value = p.p_value;
    cell.basis = "paired";
    double floor = default_floor;
    std::optional<PairedInterval> aa;
    if (in.noise && !s.aa.empty()) {
      aa = paired_interval(log_ratios(s.aa, s.a), in.confidence);
      floor = noise_floor_of(*aa, default_floor);  // an A/A series can raise the floor, never lower it
      cell.noise_runs = 1;
      cell.noise_factor = std::exp(floor);
    }
    // A step smaller than half the floor cannot move a verdict across it: only larger ones make a cell unknown.
    const ChangePoint cp = change_point(d, floor / 2);
    const DuetVerdict v = duet_verdict(p, cp, floor);
    cell.verdict = v.verdict;
    cell.note = v.note;
    if (in.noise && !aa) cell.note += std::string(cell.note.empty() ? "" : "; ") + "no A/A series: the default floor";
    cell.state_a = mean_state(s.state_a);
    cell.state_b = mean_state(s.state_b);
    for (const auto& diff : state_differences(cell.state_a, cell.state_b)) cell.state_differs.push_back(diff.signal);
    nlohmann::json sj = {{"key", s.key}, {"calls_per_rep", s.calls}, {"reps_per_batch", s.reps}, {"a", s.a}, {"b", s.b},
                         {"log_ratios", d}, {"interval", interval_json(p)}, {"noise_floor", std::expm1(floor)},
                         {"floor_source", aa ? "A/A worker in the same rounds" : fmt::format("default --threshold {:g} %", in.threshold * 100)},
                         {"change_point", {{"tested", cp.tested}, {"found", cp.found}, {"round", cp.at + 1},
                                           {"ratio_before", std::exp(cp.before)}, {"ratio_after", std::exp(cp.after)},
                                           {"p_value", cp.p_value}}}};
    if (aa) {
      sj["aa"] = s.aa;
      sj["aa_interval"] = interval_json(*aa);
    }
    series.push_back(std::move(sj));
    c.cells.push_back(std::move(cell));
  }
  o.json = c.json();
  o.json["method"] = "duet";
  o.json["method_detail"] =
      "per round, one batch of A and one of B (and of A', with --noise) of the same cell, back to back in a random "
      "order; ratio = exp(mean over rounds of log(median B batch / median A batch)); its interval Student-t on those "
      "paired log ratios (df = rounds - 1); p_value the paired t test; verdict faster/slower only when the whole "
      "interval lies beyond the noise floor (threshold; with --noise, per cell the farther end of the A'/A interval "
      "where that is more: noise_factor); unknown where a CUSUM change-point permutation test "
      "(999 permutations, p < 0.01) finds a step of at least half the floor in the paired series";
  o.json["duet"] = in.meta;
  o.json["duet"]["series"] = series;
  for (std::size_t i = 0; i < c.cells.size(); ++i) o.json["cells"][i]["rounds"] = c.cells[i].rounds_a;

  std::string md = fmt::format("# duet: B / A\n\nmethod: duet. A = `{}`; B = `{}`.\n\n", in.run_a, in.run_b);
  md += fmt::format(
      "Each round timed one batch of A and one of B of every cell back to back, in a random order. ratio = the "
      "geometric mean of the per-round B/A ratios, with its {:.0f} % Student-t interval. Verdict `faster`/`slower` "
      "only when the whole interval lies beyond the noise floor ({}); `unknown` where the paired ratio moved during "
      "the run (a change point).\n\n",
      in.confidence * 100,
      in.noise ? fmt::format("{:.1f} %, or per cell the farther end of the A/A worker's interval where that is more: "
                             "`between runs`", in.threshold * 100)
               : fmt::format("{:.1f} %, the stated default", in.threshold * 100));
  for (const auto& n : in.notes) md += "- " + n + "\n";
  if (!in.notes.empty()) md += "\n";
  const std::string table = c.markdown();
  const auto at = table.find("| folder");
  md += at == std::string::npos ? table : table.substr(at);
  o.markdown = md;
  return o;
}

void write_duet(const DuetOutcome& o, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  o.comparison.table().write(dir / "duet.csv");
  write_file_atomic(dir / "duet.json", o.json.dump(2) + "\n");
  write_file_atomic(dir / "duet.md", o.markdown);
}

}  // namespace bap::report
