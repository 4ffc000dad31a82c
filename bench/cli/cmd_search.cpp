// bapbench search: the QCP search of sec. 4.3 (eq. 6 and 9) over FDF × nd × b, with the grid as CSV.
#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"
#include "bench/cli/run_args.h"
#include "bench/runner/progress.h"
#include "bench/runner/time_limit.h"
#include "codecs/bapindex/qcp_search.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "reports/csv.h"

namespace bap::cli {
namespace {

struct SearchArgs {
  MotionArgs motion;
  double f = 0.35, gamma = 1, delta = 1;
  std::size_t budget_bytes = 0;  // 0: ⌊f·4mn⌋
  std::string bits = "8";
  int nd_min = 30, nd_max = -1, nd_step = 1, fdf_min = 0, fdf_max = -1;
  bool pack = false, both_layouts = false, closed_loop = false, unwrap = false;
  std::string lut = "selective";
  double alpha = 1.0, rqt = 10000.0;
  std::string grid;
  std::string progress = "auto";
  int threads = 0;
  bool json = false;
  double time_limit = 0;  // seconds; 0: none
};

std::vector<int> parse_bits(const std::string& spec) {
  std::vector<int> out;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const int b = std::stoi(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
      out.push_back(b);
    } catch (const std::exception&) {
      throw UsageError(fmt::format("--bits expects a comma-separated list of integers, got '{}'", spec));
    }
  }
  if (out.empty()) throw UsageError("--bits is empty");
  return out;
}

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

void run_search(const SearchArgs& a) {
  const bench::TimeLimit limit(a.time_limit);
  bapindex::SearchOptions o;
  o.stop = limit.predicate();
  o.f = a.f;
  o.budget_bytes = a.budget_bytes;
  o.gamma = a.gamma;
  o.delta = a.delta;
  o.bits = parse_bits(a.bits);
  o.packs = a.both_layouts ? std::vector<bool>{false, true} : std::vector<bool>{a.pack};
  o.nd_min = a.nd_min;
  o.nd_max = a.nd_max;
  o.nd_step = a.nd_step;
  o.fdf_min = a.fdf_min;
  o.fdf_max = a.fdf_max;
  o.base.lut = bapindex::parse_table_mode(a.lut);
  o.base.alpha = a.alpha;
  o.base.rqt = a.rqt;
  o.base.closed_loop = a.closed_loop;
  o.base.unwrap = a.unwrap;
  if (!a.grid.empty()) check_output_file(a.grid, "--grid");  // before the search, not after it
  Motion m = a.motion.load();
  if (a.threads > 0) omp_set_num_threads(a.threads);
  bench::Progress progress(0, a.progress);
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
  const auto t1 = std::chrono::steady_clock::now();
  progress.finish();
  if (!a.grid.empty()) grid_table(r).write(a.grid);
  // Cut short: the best is of the points searched, so "nothing feasible" (exit 1) is not established.
  const bool cut_short = r.tasks_skipped > 0;
  const int exit_code = cut_short ? kExitTimeLimit : r.feasible ? kExitOk : kExitFailure;
  auto report_cut = [&] {
    if (cut_short)
      fmt::print(stderr, "bapbench: {}: cut short by --time-limit {:g} s: {} of {} (b, nd) tasks searched, {} skipped\n",
                 m.source, a.time_limit, r.tasks_total - r.tasks_skipped, r.tasks_total,
                 r.tasks_skipped);
    set_exit_code(exit_code);
  };
  if (a.json) {
    auto point = [&](const bapindex::GridPoint& p) {
      return nlohmann::json{{"fdf", p.fdf}, {"nd", p.nd}, {"bits", p.bits}, {"packed", p.packed},
                            {"size_bytes", p.size_bytes}, {"file_bytes", p.file_bytes},
                            {"def_units", p.def}, {"def_cm", p.def * r.metres_per_unit * 100},
                            {"max_error_cm", p.max_error * r.metres_per_unit * 100}, {"merit", p.merit},
                            {"feasible", p.feasible}};
    };
    nlohmann::json j = {{"file", m.source}, {"n", r.n}, {"m", r.m}, {"f", r.f}, {"gamma", r.gamma}, {"delta", r.delta},
                        {"budget_bytes", r.budget_bytes},
                        {"budget_rule", "feasible: file_bytes (T + " + std::to_string(bapindex::kFileOverheadBytes) +
                                            " bytes of header and trailer) <= budget_bytes"},
                        {"raw_bytes", bapindex::raw_bytes(r.n, r.m)},
                        {"grid_points", r.grid.size()}, {"feasible", r.feasible},
                        {"tasks_total", r.tasks_total}, {"tasks_skipped", r.tasks_skipped}, {"cut_short", cut_short},
                        {"search_s", std::chrono::duration<double>(t1 - t0).count()},
                        {"search_s_source", "measured:steady_clock"}, {"threads", omp_get_max_threads()},
                        {"grid_file", a.grid.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.grid)}};
    if (!r.grid.empty()) j[r.feasible ? "best" : "nearest"] = point(r.best);
    fmt::print("{}\n", j.dump(2));
    report_cut();
    return;
  }
  fmt::print("{}: n = {}, m = {}; {} grid points in {:.3f} s (steady_clock, one run)\n", m.source, r.n, r.m,
             r.grid.size(), std::chrono::duration<double>(t1 - t0).count());
  if (a.budget_bytes > 0)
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
  report_cut();
}

const Registration reg(
    "search",
    "QCP search (sec. 4.3): minimise T^γ·DEF^δ over FDF × nd × b subject to file bytes ≤ ⌊f·4mn⌋ (or --budget-bytes); "
    "exit 1 when nothing is feasible",
    [](CLI::App& sub) {
      auto a = std::make_shared<SearchArgs>();
      a->motion.add(sub);
      sub.add_option("--f", a->f, "size budget as a fraction of the raw 4mn bytes: the file may take ⌊f·4mn⌋ bytes (eq. 6)")
          ->check(positive())
          ->capture_default_str();
      sub.add_option("--budget-bytes", a->budget_bytes,
                     "size budget in file bytes instead of --f (e.g. an MPEG-4 file's size, as Table 2)")
          ->check(positive())
          ->excludes("--f");
      sub.add_option("--gamma", a->gamma, "exponent of T in M (eq. 9)")->check(non_negative())->capture_default_str();
      sub.add_option("--delta", a->delta, "exponent of DEF in M (eq. 9)")->check(non_negative())->capture_default_str();
      sub.add_option("--bits", a->bits, "index bits to try, e.g. 8 or 4,6,8")->type_name("INT[,INT...]")->capture_default_str();
      sub.add_option("--nd-min", a->nd_min, "smallest segment length")->check(positive())->capture_default_str();
      sub.add_option("--nd-max", a->nd_max, "largest segment length (default n − 1: one segment)");
      sub.add_option("--nd-step", a->nd_step, "segment length step")->check(positive())->capture_default_str();
      sub.add_option("--fdf-min", a->fdf_min, "smallest FDF")->check(non_negative())->capture_default_str();
      sub.add_option("--fdf-max", a->fdf_max, "largest FDF (default m)");
      sub.add_flag("--pack", a->pack, "bit-packed indices (b bits each) instead of ⌈b/8⌉ bytes");
      sub.add_flag("--both-layouts", a->both_layouts, "enumerate byte and bit-packed indices");
      sub.add_flag("--closed-loop", a->closed_loop, "index against the reconstructed previous row");
      sub.add_flag("--unwrap", a->unwrap, "unwrap Euler angles across ±180° before differencing");
      sub.add_option("--lut", a->lut, "table mode selective | mean | weighted")->type_name("MODE")->capture_default_str();
      sub.add_option("--alpha", a->alpha, "eq. 1 exponent for --lut weighted")->capture_default_str();
      sub.add_option("--rqt", a->rqt, "resolution term M")->capture_default_str();
      sub.add_option("-o,--out,--grid", a->grid, "write every grid point as CSV (fdf,nd,bits,packed,size_bytes,...)")
          ->type_name("FILE");
      sub.add_flag("--json", a->json, "print the result as JSON on stdout instead of text");
      sub.add_option("--threads", a->threads, "OpenMP threads (0: every core)")->check(non_negative())->capture_default_str();
      add_progress_option(sub, a->progress);
      add_time_limit_option(sub, a->time_limit);
      sub.callback([a] { run_search(*a); });
    },
    40);

}  // namespace
}  // namespace bap::cli
