// The QCP search (sec. 4.3) on real clips: DEF trends, closed loop, feasibility, agreement with
// the real encode → decode → FK path.
#include <catch2/catch.hpp>

#include <atomic>

#include "bapindex_helpers.h"
#include "codecs/bapindex/impl/cached_fk.h"
#include "codecs/bapindex/qcp_search.h"
#include "base/error.h"
#include "codecs/motion/metrics.h"

using namespace bap;
using namespace bap::bapindex;

namespace {
double def_of(const Motion& mo, const Params& p) {
  const MotionMatrix X = test::decode_X(encode(mo, p), std::size_t(mo.frames()), std::size_t(mo.dofs()));
  return distortion(mo, X).def;
}
}  // namespace

TEST_CASE("the cached FK agrees with bap::ForwardKinematics on every ASF clip", "[bapindex][search]") {
  for (const auto& name : test::default_clips()) {
    const Motion& mo = test::clip(name);
    const JointPositions ref = ForwardKinematics(mo.skeleton).positions(mo.X);
    const impl::CachedFk fk(mo.skeleton, mo.X);
    INFO(name);
    CHECK((fk.original() - ref).cwiseAbs().maxCoeff() < 1e-9);
    // A perturbed motion, recomputed from column 10 on, against the reference FK of the same motion.
    MotionMatrix X = mo.X;
    for (Eigen::Index c = 10; c < X.cols(); ++c) X.col(c).array() += 1.5f;
    JointPositions out(ref.rows(), ref.cols());
    std::vector<double> scratch;
    fk.positions(X.data(), 10, out, scratch);
    CHECK((out - ForwardKinematics(mo.skeleton).positions(X)).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("grid DEF equals the DEF of encode → decode → FK", "[bapindex][search]") {
  const Motion& mo = test::clip("02_03");
  for (int variant = 0; variant < 4; ++variant) {
    const bool closed = variant & 1;
    const FdfOrder order = variant & 2 ? FdfOrder::level : FdfOrder::file;
    SearchOptions o;
    o.base.fdf_order = order;
    o.fdf_min = 0;
    o.fdf_max = 12;
    o.nd_min = 40;
    o.nd_max = 172;
    o.nd_step = 66;
    o.bits = {4, 8};
    o.base.closed_loop = closed;
    const SearchResult r = qcp_search(mo, o);
    REQUIRE(r.grid.size() == 13 * 3 * 2);
    for (std::size_t k = 0; k < r.grid.size(); k += 7) {
      const GridPoint& g = r.grid[k];
      Params p = o.base;
      p.fdf = g.fdf;
      p.nd = g.nd;
      p.bits = g.bits;
      INFO("FDF=" << g.fdf << " nd=" << g.nd << " b=" << g.bits << " closed=" << closed << " level order="
                   << (order == FdfOrder::level));
      CHECK(g.def == Approx(def_of(mo, p)).epsilon(1e-9));
      CHECK(g.size_bytes + kFileOverheadBytes == encode(mo, p).bytes.size());
    }
  }
}

TEST_CASE("DEF falls on average over the grid as FDF grows", "[bapindex][search]") {
  for (const char* name : {"02_03", "16_05"}) {
    const Motion& mo = test::clip(name);
    SearchOptions o;
    o.nd_step = 8;
    const SearchResult r = qcp_search(mo, o);
    const int m = static_cast<int>(mo.dofs());
    std::vector<double> sum(std::size_t(m) + 1, 0.0), cnt(std::size_t(m) + 1, 0.0);
    for (const auto& g : r.grid) sum[std::size_t(g.fdf)] += g.def, cnt[std::size_t(g.fdf)] += 1;
    auto mean_over = [&](int a, int b) {
      double s = 0, c = 0;
      for (int f = a; f <= b; ++f) s += sum[std::size_t(f)], c += cnt[std::size_t(f)];
      return s / c;
    };
    INFO(name);
    // Thirds of the FDF range, then the two ends.
    CHECK(mean_over(0, 20) > mean_over(21, 41));
    CHECK(mean_over(21, 41) > mean_over(42, 61));
    CHECK(sum[std::size_t(m)] == 0.0);  // FDF = m is lossless
    CHECK(mean_over(0, 0) > mean_over(6, 6));  // the root's six columns matter most
  }
}

TEST_CASE("closed-loop option: --closed-loop gives DEF ≤ open loop at the same size on the jog and walk clips", "[bapindex][search]") {
  for (const char* name : {"02_03", "02_01"}) {
    const Motion& mo = test::clip(name);
    SearchOptions o;
    o.nd_step = 16;
    o.fdf_max = 40;
    const SearchResult open = qcp_search(mo, o);
    o.base.closed_loop = true;
    const SearchResult closed = qcp_search(mo, o);
    REQUIRE(open.grid.size() == closed.grid.size());
    double so = 0, sc = 0;
    std::size_t worse = 0;
    for (std::size_t k = 0; k < open.grid.size(); ++k) {
      REQUIRE(open.grid[k].size_bytes == closed.grid[k].size_bytes);
      so += open.grid[k].def;
      sc += closed.grid[k].def;
      worse += closed.grid[k].def > open.grid[k].def;
    }
    INFO(name << ": open mean DEF " << so / double(open.grid.size()) << ", closed " << sc / double(open.grid.size())
              << ", closed worse at " << worse << " of " << open.grid.size());
    CHECK(worse == 0);
    CHECK(sc < so);
    // The paper's default point too.
    Params p;
    const double dopen = def_of(mo, p);
    p.closed_loop = true;
    CHECK(def_of(mo, p) <= dopen);
  }
}

TEST_CASE("the best point is the feasible minimum of M — no feasible point is said so", "[bapindex][search]") {
  const Motion& mo = test::clip("02_03");
  SearchOptions o;
  o.nd_step = 10;
  const SearchResult r = qcp_search(mo, o);
  REQUIRE(r.feasible);
  CHECK(r.budget_bytes == std::size_t(0.35 * 4 * 62 * 173));
  CHECK(r.best.file_bytes <= r.budget_bytes);
  for (const auto& g : r.grid) {
    CHECK(g.file_bytes == g.size_bytes + 64);  // 60 header bytes before I, 4 trailer bytes (FORMAT.md)
    CHECK(g.feasible == (g.file_bytes <= r.budget_bytes));
    if (g.feasible) CHECK(r.best.merit <= g.merit);
  }
  // f too small for any point: the nearest (smallest T) comes back, marked infeasible.
  const SearchResult none = select_best(r, 0.01);
  CHECK_FALSE(none.feasible);
  for (const auto& g : none.grid) CHECK(none.best.size_bytes <= g.size_bytes);
  // The DEF–T curve (Fig. 5): a larger budget never gives a worse M.
  std::vector<std::size_t> budgets;
  for (double f : {0.2, 0.25, 0.3, 0.35, 0.5, 0.8}) budgets.push_back(budget_of_fraction(f, 173, 62));
  const auto curve = def_t_curve(r, budgets);
  for (std::size_t k = 1; k < curve.size(); ++k)
    if (curve[k - 1].feasible) CHECK(curve[k].point.merit <= curve[k - 1].point.merit);
}

TEST_CASE("feasible means the real file fits the byte budget, not T alone", "[bapindex][search]") {
  const Motion& mo = test::clip("02_03");
  SearchOptions o;
  o.nd_step = 30;
  o.fdf_max = 10;
  const SearchResult all = qcp_search(mo, o);
  const auto smallest = std::min_element(all.grid.begin(), all.grid.end(), [](const auto& a, const auto& b) {
    return a.file_bytes < b.file_bytes;
  });
  // One byte below the smallest file: T fits by 63 bytes, the file does not.
  o.budget_bytes = smallest->file_bytes - 1;
  const SearchResult tight = qcp_search(mo, o);
  CHECK(tight.budget_bytes == smallest->file_bytes - 1);
  CHECK(tight.best.size_bytes < tight.budget_bytes);
  CHECK_FALSE(tight.feasible);
  // At exactly its size it is the one feasible point, and the real encoder writes a file of that many bytes.
  o.budget_bytes = smallest->file_bytes;
  const SearchResult exact = qcp_search(mo, o);
  REQUIRE(exact.feasible);
  CHECK(exact.best.file_bytes == o.budget_bytes);
  CHECK(exact.f == Approx(double(o.budget_bytes) / (4.0 * 62 * 173)));
  Params p;
  p.fdf = exact.best.fdf;
  p.nd = exact.best.nd;
  p.bits = exact.best.bits;
  CHECK(encode(mo, p).bytes.size() == o.budget_bytes);
  // f gives ⌊f·4mn⌋ file bytes: the same budget.
  CHECK(budget_of_fraction(0.35, 173, 62) == std::size_t(0.35 * 4 * 62 * 173));
  CHECK_THROWS_AS(budget_of_fraction(0, 173, 62), UsageError);
}

TEST_CASE("search options out of range are usage errors", "[bapindex][search]") {
  const Motion& mo = test::clip("02_03");
  SearchOptions o;
  o.fdf_max = 63;
  CHECK_THROWS_AS(qcp_search(mo, o), UsageError);
  o = SearchOptions{};
  o.nd_min = 0;
  CHECK_THROWS_AS(qcp_search(mo, o), UsageError);
  o = SearchOptions{};
  o.nd_step = 0;
  CHECK_THROWS_AS(qcp_search(mo, o), UsageError);
  o = SearchOptions{};
  o.bits = {8, 17};
  CHECK_THROWS_AS(qcp_search(mo, o), UsageError);
  o = SearchOptions{};
  o.f = 0;
  CHECK_THROWS_AS(qcp_search(mo, o), UsageError);
}

TEST_CASE("packed and byte layouts share DEF and differ in T", "[bapindex][search]") {
  const Motion& mo = test::clip("02_03");
  SearchOptions o;
  o.bits = {4};
  o.packs = {false, true};
  o.nd_step = 40;
  const SearchResult r = qcp_search(mo, o);
  for (std::size_t k = 0; k + 1 < r.grid.size(); k += 2) {
    REQUIRE(r.grid[k].def == r.grid[k + 1].def);
    // b = 4: one byte per index against half a byte, rounded up once per segment (FORMAT.md).
    const std::size_t rows = 172, nd = static_cast<std::size_t>(r.grid[k].nd), cols = 62 - std::size_t(r.grid[k].fdf);
    std::size_t saved = 0;
    for (std::size_t row0 = 0; row0 < rows; row0 += nd) {
      const std::size_t values = std::min(nd, rows - row0) * cols;
      saved += values - (values * 4 + 7) / 8;
    }
    INFO("FDF " << r.grid[k].fdf << " nd " << nd);
    CHECK(r.grid[k].size_bytes - r.grid[k + 1].size_bytes == saved);
  }
}

TEST_CASE("a stop predicate leaves the skipped (b, nd) tasks out and keeps the others exactly", "[bapindex][search]") {
  const Motion& mo = test::clip("02_03");
  SearchOptions o;
  o.fdf_max = 6;
  o.nd_min = 30;
  o.nd_step = 20;
  o.bits = {6, 8};
  const SearchResult full = qcp_search(mo, o);
  const std::size_t per_task = 7;  // FDF 0..6, one layout
  REQUIRE(full.tasks_total * per_task == full.grid.size());
  CHECK(full.tasks_skipped == 0);
  std::atomic<int> asked{0};
  o.stop = [&] { return ++asked > 3; };  // three tasks run, on whichever threads
  const SearchResult part = qcp_search(mo, o);
  CHECK(part.tasks_total == full.tasks_total);
  CHECK(part.tasks_skipped == full.tasks_total - 3);
  REQUIRE(part.grid.size() == 3 * per_task);
  // Every kept point is the full search's point of the same (b, nd, FDF), with the same DEF.
  for (const GridPoint& g : part.grid) {
    bool found = false;
    for (const GridPoint& f : full.grid)
      if (f.bits == g.bits && f.nd == g.nd && f.fdf == g.fdf) {
        found = true;
        CHECK(f.def == g.def);
        CHECK(f.size_bytes == g.size_bytes);
      }
    CHECK(found);
  }
  o.stop = [] { return true; };
  const SearchResult none = qcp_search(mo, o);
  CHECK(none.grid.empty());
  CHECK_FALSE(none.feasible);
  CHECK(none.tasks_skipped == none.tasks_total);
}
