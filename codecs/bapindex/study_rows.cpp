// BAP-Indexing's rows of the study: Table 1's FDF = 0 and 6 streams, Table 2's QCP searches (b = 8,
// bit-packed b ∈ 4..8, closed loop) at the budget row's bytes, and the searched grid and curves of
// Figs. 4–6.
#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "codecs/bapindex/bapindex.h"
#include "codecs/bapindex/qcp_search.h"
#include "codecs/bapindex/size_model.h"
#include "codecs/bapindex/study_rows.h"
#include "codecs/motion/euler.h"

namespace bap::bapindex {
namespace {

int whole_clip_nd(const Motion& m) { return static_cast<int>(m.frames()) - 1; }  // all of d in one segment

CodecOptions options_of(int fdf, int bits, int nd, bool packed, bool closed_loop) {
  CodecOptions o{{"fdf", std::to_string(fdf)}, {"bits", std::to_string(bits)}, {"nd", std::to_string(nd)}};
  // emplace, not operator[] = "1": GCC 12 -O3 raises a false -Wrestrict on the latter here
  if (packed) o.emplace("pack", "1");
  if (closed_loop) o.emplace("closed-loop", "1");
  return o;
}

// The searches' common grid: b = 8 byte indices, nd from nd_min in the study's step, at the budget.
SearchOptions budget_search(const StudyContext& ctx) {
  const int whole = whole_clip_nd(ctx.motion);
  SearchOptions so;
  so.budget_bytes = ctx.budget_bytes;  // the search's own rule (fits): the whole file fits
  so.bits = {8};
  so.packs = {false};
  so.nd_min = std::min<int>(ctx.params.nd_min, std::max(1, whole));
  so.nd_step = ctx.params.nd_step > 0
                   ? ctx.params.nd_step
                   : auto_nd_step(static_cast<std::size_t>(ctx.motion.frames()), so.nd_min, ctx.params.max_nd_values);
  return so;
}

StudyChoice choice_of(const SearchResult& r, bool closed_loop) {
  StudyChoice c;
  c.options = options_of(r.best.fdf, r.best.bits, r.best.nd, r.best.packed, closed_loop);
  c.feasible = r.feasible;
  c.settings = {{"fdf", TableCell::integer(r.best.fdf)},
                {"nd", TableCell::integer(r.best.nd)},
                {"bits", TableCell::integer(r.best.bits)},
                {"packed", TableCell::boolean(r.best.packed)}};
  return c;
}

double cm(double units, const Motion& m) { return units * m.skeleton.metres_per_unit * 100; }

FigureRows fig4(const SearchResult& r, const Motion& m, std::string file) {
  FigureRows f{std::move(file), 0, {"fdf", "nd", "bits", "def_units", "def_cm", "max_error_cm"}, {}};
  for (const auto& g : r.grid)
    f.rows.push_back({TableCell::integer(g.fdf), TableCell::integer(g.nd), TableCell::integer(g.bits),
                      TableCell::real(g.def), TableCell::real(cm(g.def, m), 4), TableCell::real(cm(g.max_error, m), 4)});
  return f;
}

FigureRows fig6(const SearchResult& r, const Motion& m) {
  const double raw = static_cast<double>(raw_bytes(static_cast<std::size_t>(m.frames()), static_cast<std::size_t>(m.dofs())));
  FigureRows f{"fig6_{motion}.csv", 0, {"fdf", "nd", "bits", "size_bytes", "file_bytes", "size_over_raw"}, {}};
  for (const auto& g : r.grid)
    f.rows.push_back({TableCell::integer(g.fdf), TableCell::integer(g.nd), TableCell::integer(g.bits),
                      TableCell::integer(static_cast<long long>(g.size_bytes)),
                      TableCell::integer(static_cast<long long>(g.file_bytes)),
                      TableCell::real(static_cast<double>(g.file_bytes) / raw)});
  return f;
}

const std::vector<std::string> kFig5Header = {"series", "f", "budget_bytes", "feasible", "fdf", "nd", "file_bytes",
                                              "def_units", "def_cm", "mpeg4_point"};

// Fig. 5: the best point of one grid for each budget fraction f (⌊f·4mn⌋ file bytes), then at the
// budget row's exact size.
FigureRows fig5(const SearchResult& r, const StudyContext& ctx, const std::string& series, int order) {
  const Motion& m = ctx.motion;
  std::vector<double> fs = ctx.params.curve_f;
  if (fs.empty())
    for (int k = 2; k <= 60; ++k) fs.push_back(k / 100.0);
  std::vector<std::size_t> budgets;
  for (double f : fs)
    budgets.push_back(budget_of_fraction(f, static_cast<std::size_t>(m.frames()), static_cast<std::size_t>(m.dofs())));
  fs.push_back(ctx.budget_fraction);
  budgets.push_back(ctx.budget_bytes);
  const auto curve = def_t_curve(r, budgets);
  FigureRows out{"fig5_{motion}.csv", order, kFig5Header, {}};
  // In the order of f, the swept variable: the point at the budget row's size is searched last but
  // belongs among the others (a curve plotted in search order doubles back to it).
  std::vector<std::size_t> by_f(curve.size());
  for (std::size_t k = 0; k < by_f.size(); ++k) by_f[k] = k;
  std::stable_sort(by_f.begin(), by_f.end(), [&](std::size_t a, std::size_t b) { return fs[a] < fs[b]; });
  for (const std::size_t k : by_f) {
    const auto& p = curve[k];
    std::vector<TableCell> row = {TableCell::text(series), TableCell::real(fs[k], 6),
                                  TableCell::integer(static_cast<long long>(budgets[k])), TableCell::boolean(p.feasible)};
    if (p.feasible) {
      for (TableCell c : {TableCell::integer(p.point.fdf), TableCell::integer(p.point.nd),
                          TableCell::integer(static_cast<long long>(p.point.file_bytes)), TableCell::real(p.point.def),
                          TableCell::real(cm(p.point.def, m), 4)})
        row.push_back(c);
    } else {
      row.insert(row.end(), 5, TableCell::text(""));
    }
    row.push_back(TableCell::boolean(k + 1 == curve.size()));
    out.rows.push_back(std::move(row));
  }
  return out;
}

// The budget row's own point, after the curves.
FigureRows fig5_budget_point(const StudyContext& ctx) {
  return {"fig5_{motion}.csv", 2, kFig5Header,
          {{TableCell::text(ctx.budget_label), TableCell::real(ctx.budget_fraction, 6),
            TableCell::integer(static_cast<long long>(ctx.budget_bytes)), TableCell::boolean(true), TableCell::text(""),
            TableCell::text(""), TableCell::integer(static_cast<long long>(ctx.budget_bytes)),
            TableCell::real(ctx.budget_def), TableCell::real(ctx.budget_def_cm, 4), TableCell::boolean(true)}}};
}

// Fig. 4 in both FDF orders, compared at equal FDF and nd (equal size but for the level order's
// 2m-byte column order): the sentence summary.md gives.
std::string fdf_order_note(const SearchResult& file, const SearchResult& level, const Motion& m) {
  if (level.grid.size() != file.grid.size() || file.grid.empty()) return "";
  std::size_t lower = 0, compared = 0;
  double sum_file = 0, sum_level = 0;
  for (std::size_t k = 0; k < file.grid.size(); ++k) {
    const GridPoint &f = file.grid[k], &l = level.grid[k];
    if (f.fdf != l.fdf || f.nd != l.nd || f.fdf == 0) continue;  // FDF 0 is the same stream in both orders
    ++compared;
    lower += l.def < f.def;
    sum_file += f.def, sum_level += l.def;
  }
  if (compared == 0) return "";
  return fmt::format("FDF order (Fig. 4, `fig4_<motion>.csv` file order, `fig4_<motion>_level.csv` level order, at "
                     "equal FDF and nd; the level order stores its column order in 2m bytes more): level order lower at "
                     "{} of {} points, mean DEF {:.2f} cm (file) vs {:.2f} cm (level).",
                     lower, compared, cm(sum_file / double(compared), m), cm(sum_level / double(compared), m));
}

StudyRow table1_row(int fdf) {
  StudyRow row;
  row.label = fmt::format("bai_fdf{}", fdf);
  row.title = fmt::format("BAI FDF={}", fdf);
  row.table1 = true;
  row.table2 = false;
  row.choose = [fdf](const StudyContext& ctx, const std::any&) {
    return StudyChoice{options_of(fdf, 8, whole_clip_nd(ctx.motion), false, false)};
  };
  return row;
}

}  // namespace

int auto_nd_step(std::size_t n, int nd_min, int max_nd_values) {
  const long long span = static_cast<long long>(n) - nd_min;  // nd runs nd_min..n
  if (span <= 0 || max_nd_values <= 1) return 1;
  return static_cast<int>(std::max<long long>(1, (span + max_nd_values - 2) / (max_nd_values - 1)));
}

std::vector<StudyRow> study_rows() {
  StudyRow b8;
  b8.label = "bai8";
  b8.title = "BAI b=8";
  b8.reference = b8.fits_budget = true;
  b8.def_cm_precision = 6;
  b8.encode_timing = "bai";
  b8.search_timing = "qcp_search";
  b8.search = [](const StudyContext& ctx) { return std::any(qcp_search(ctx.motion, budget_search(ctx))); };
  b8.choose = [](const StudyContext& ctx, const std::any& searched) {
    const auto& r8 = std::any_cast<const SearchResult&>(searched);
    SearchOptions sl = budget_search(ctx);
    sl.base.fdf_order = FdfOrder::level;
    const SearchResult level = qcp_search(ctx.motion, sl);
    StudyChoice c = choice_of(r8, false);
    c.clip_cells = {{"grid_points", TableCell::integer(static_cast<long long>(r8.grid.size()))},
                    {"nd_step", TableCell::integer(budget_search(ctx).nd_step)}};
    c.table3_cells = {{"qcp_search_grid_points", TableCell::integer(static_cast<long long>(r8.grid.size()))}};
    c.figures = {fig4(r8, ctx.motion, "fig4_{motion}.csv"), fig4(level, ctx.motion, "fig4_{motion}_level.csv"),
                 fig6(r8, ctx.motion), fig5(r8, ctx, "bai-open", 0), fig5_budget_point(ctx)};
    if (std::string note = fdf_order_note(r8, level, ctx.motion); !note.empty()) c.notes.push_back(std::move(note));
    return c;
  };

  StudyRow packed;
  packed.label = "bai_packed";
  packed.title = "BAI packed b=4..8";
  packed.fits_budget = true;
  packed.def_cm_precision = 6;
  packed.choose = [](const StudyContext& ctx, const std::any&) {
    SearchOptions sp = budget_search(ctx);
    sp.bits = ctx.params.packed_bits;
    sp.packs = {true};
    return choice_of(qcp_search(ctx.motion, sp), false);
  };

  StudyRow closed;
  closed.label = "bai_closed";
  closed.title = "BAI b=8 closed-loop";
  closed.fits_budget = closed.closed_loop = true;
  closed.def_cm_precision = 6;
  closed.choose = [](const StudyContext& ctx, const std::any&) {
    SearchOptions sc = budget_search(ctx);
    sc.base.closed_loop = true;
    // Same poses, continuous Euler triples: no 180° flips for the closed loop to chase.
    const bool continuous = ctx.params.euler_continuity;
    const SearchResult rc = qcp_search(continuous ? euler_continuous(ctx.motion) : ctx.motion, sc);
    StudyChoice c = choice_of(rc, true);
    if (continuous) c.input = [](const Motion& m) { return euler_continuous(m); };
    c.figures = {fig5(rc, ctx, "bai-closed", 1)};  // Fig. 5's closed-loop curve, same budgets
    return c;
  };
  return {table1_row(0), table1_row(6), std::move(b8), std::move(packed), std::move(closed)};
}

}  // namespace bap::bapindex
