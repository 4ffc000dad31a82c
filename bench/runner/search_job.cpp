#include "bench/runner/search_job.h"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "bench/runner/progress.h"
#include "bench/runner/time_limit.h"
#include "reports/csv.h"

namespace bap::bench {
namespace {

void print_point(const char* label, const bapindex::GridPoint& p, const bapindex::SearchResult& r) {
  const double raw = static_cast<double>(bapindex::raw_bytes(r.n, r.m));
  const double cm = r.metres_per_unit * 100;
  fmt::print("{} FDF={} nd={} b={}{}: T = {} bytes ({:.4f} of raw {}; file {} bytes), DEF = {:.6f} units ({:.4f} cm), "
             "max error {:.6f} units ({:.4f} cm), M = {:.6g}\n",
             label, p.fdf, p.nd, p.bits, p.packed ? " packed" : "", p.size_bytes,
             static_cast<double>(p.size_bytes) / raw, static_cast<std::size_t>(raw), p.file_bytes, p.def, p.def * cm, p.max_error, p.max_error * cm, p.merit);
}

// Every grid point; DEF and max error in skeleton length units and in cm.
report::CsvTable grid_table(const bapindex::SearchResult& r) {
  report::CsvTable t({"fdf", "nd", "bits", "packed", "size_bytes", "file_bytes", "size_over_raw", "def_units",
                      "max_error_units", "def_cm", "max_error_cm", "merit", "feasible"});
  const double raw = static_cast<double>(bapindex::raw_bytes(r.n, r.m));
  const double cm = r.metres_per_unit * 100;
  for (const bapindex::GridPoint& p : r.grid) {
    t.cell_int(p.fdf).cell_int(p.nd).cell_int(p.bits).cell_bool(p.packed).cell_int(static_cast<long long>(p.size_bytes));
    t.cell_int(static_cast<long long>(p.file_bytes));
    t.cell(static_cast<double>(p.size_bytes) / raw, 6).cell(p.def, 9).cell(p.max_error, 9);
    t.cell(p.def * cm, 9).cell(p.max_error * cm, 9).cell(p.merit, 9).cell_bool(p.feasible);
    t.end_row();
  }
  return t;
}

nlohmann::json point_json(const bapindex::GridPoint& p, const bapindex::SearchResult& r) {
  return nlohmann::json{{"fdf", p.fdf}, {"nd", p.nd}, {"bits", p.bits}, {"packed", p.packed},
                        {"size_bytes", p.size_bytes}, {"file_bytes", p.file_bytes},
                        {"def_units", p.def}, {"def_cm", p.def * r.metres_per_unit * 100},
                        {"max_error_cm", p.max_error * r.metres_per_unit * 100}, {"merit", p.merit},
                        {"feasible", p.feasible}};
}

void print_json(const SearchJob& a, const Motion& m, const bapindex::SearchResult& r, double search_s) {
  nlohmann::json j = {{"file", m.source}, {"n", r.n}, {"m", r.m}, {"f", r.f}, {"gamma", r.gamma}, {"delta", r.delta},
                      {"budget_bytes", r.budget_bytes},
                      {"budget_rule", "feasible: file_bytes (T + " + std::to_string(bapindex::kFileOverheadBytes) +
                                          " bytes of header and trailer) <= budget_bytes"},
                      {"raw_bytes", bapindex::raw_bytes(r.n, r.m)},
                      {"grid_points", r.grid.size()}, {"feasible", r.feasible},
                      {"tasks_total", r.tasks_total}, {"tasks_skipped", r.tasks_skipped},
                      {"cut_short", r.tasks_skipped > 0}, {"search_s", search_s},
                      {"search_s_source", "measured:steady_clock"}, {"threads", omp_get_max_threads()},
                      {"grid_file", a.grid.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.grid)}};
  if (!r.grid.empty()) j[r.feasible ? "best" : "nearest"] = point_json(r.best, r);
  fmt::print("{}\n", j.dump(2));
}

void print_text(const SearchJob& a, const Motion& m, const bapindex::SearchResult& r, double search_s) {
  const bool cut_short = r.tasks_skipped > 0;
  fmt::print("{}: n = {}, m = {}; {} grid points in {:.3f} s (steady_clock, one run)\n", m.source, r.n, r.m,
             r.grid.size(), search_s);
  if (a.budget_given)
    fmt::print("budget: the whole file (T + {} bytes) ≤ {} bytes (--budget-bytes; f = {:.6f}, eq. 6)",
               bapindex::kFileOverheadBytes, r.budget_bytes, r.f);
  else
    fmt::print("budget: the whole file (T + {} bytes) ≤ ⌊f·4mn⌋ = ⌊{}·{}⌋ = {} bytes (eq. 6)", bapindex::kFileOverheadBytes,
               r.f, bapindex::raw_bytes(r.n, r.m), r.budget_bytes);
  fmt::print("; minimising M = T^{}·DEF^{} (eq. 9)\n", r.gamma, r.delta);
  if (r.grid.empty()) {
    fmt::print("no grid point searched before the time limit\n");
  } else if (r.feasible) {
    print_point(cut_short ? "best of the points searched" : "best", r.best, r);
  } else {
    fmt::print("no feasible point{}: every file exceeds {} bytes\n", cut_short ? " among those searched" : "",
               r.budget_bytes);
    print_point("nearest", r.best, r);
  }
  if (!a.grid.empty()) fmt::print("grid → {}\n", a.grid);
}

}  // namespace

int run_search_job(const SearchJob& a, const Motion& m) {
  const TimeLimit limit(a.time_limit);
  bapindex::SearchOptions o = a.search;
  o.stop = limit.predicate();
  if (a.threads > 0) omp_set_num_threads(a.threads);
  Progress progress(0, a.progress);
  std::size_t last_percent = 0;
  if (progress.enabled())
    o.on_progress = [&](std::size_t done, std::size_t total) {
      // at most one line per 5 % of the (b, nd) tasks
      const std::size_t percent = done * 100 / std::max<std::size_t>(total, 1);
      if (done != total && percent < last_percent + 5) return;
      last_percent = percent;
      progress.set_total(total);
      progress.set_done(done);
      progress.step(m.source, fmt::format("QCP search, {} of {} (b, nd) tasks", done, total));
    };
  const auto t0 = std::chrono::steady_clock::now();
  const bapindex::SearchResult r = bapindex::qcp_search(m, o);
  const double search_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  if (!a.grid.empty()) grid_table(r).write(a.grid);
  if (a.json) print_json(a, m, r, search_s);
  else print_text(a, m, r, search_s);
  // Cut short: the best is of the points searched, so "nothing feasible" (exit 1) is not established.
  const bool cut_short = r.tasks_skipped > 0;
  if (cut_short)
    fmt::print(stderr, "bapbench: {}: cut short by --time-limit {:g} s: {} of {} (b, nd) tasks searched, {} skipped\n",
               m.source, a.time_limit, r.tasks_total - r.tasks_skipped, r.tasks_total, r.tasks_skipped);
  return cut_short ? kExitTimeLimit : r.feasible ? kExitOk : kExitFailure;
}

}  // namespace bap::bench
