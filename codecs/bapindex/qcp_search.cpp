// QCP search (sec. 4.3). d is sorted once per clip; one task per (b, nd) splits it into its
// segments (impl/segment_lists.h), then every FDF buckets the values of the columns ≥ FDF in one
// pass that also drops the next FDF's column, reconstructs X̂ exactly as the decoder would, and
// compares it by FK against the original positions, computed once per clip (ASF skeletons: the
// block FK of impl/block_fk.h, only the joints below a non-float column).
#include "codecs/bapindex/qcp_search.h"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "codecs/bapindex/impl/bucketing.h"
#include "codecs/bapindex/impl/cached_fk.h"
#include "codecs/bapindex/impl/prepare.h"
#include "codecs/bapindex/impl/reconstruct.h"
#include "codecs/bapindex/impl/segment_lists.h"
#include "base/error.h"
#include "codecs/motion/kinematics.h"

namespace bap::bapindex {

namespace {

struct Ranges {
  std::vector<int> fdf, nd, bits;
  std::vector<bool> packs;
};

Ranges ranges_of(const SearchOptions& o, std::size_t n, std::size_t m) {
  Ranges r;
  const int fdf_max = o.fdf_max < 0 ? static_cast<int>(m) : o.fdf_max;
  // d has n − 1 rows, so every nd ≥ n − 1 is the same single segment: search up to n − 1 only.
  const int rows = std::max(1, static_cast<int>(n) - 1);
  const int nd_max = o.nd_max < 0 ? rows : std::min(o.nd_max, rows);
  if (o.fdf_min < 0 || fdf_max > static_cast<int>(m) || o.fdf_min > fdf_max)
    throw UsageError(fmt::format("search: FDF range {}..{} is not inside 0..m={}", o.fdf_min, fdf_max, m));
  if (o.nd_step < 1) throw UsageError(fmt::format("search: nd step {} must be ≥ 1", o.nd_step));
  if (o.nd_min < 1 || o.nd_min > nd_max)
    throw UsageError(fmt::format("search: nd range {}..{} is empty or below 1", o.nd_min, nd_max));
  if (o.budget_bytes == 0 && !(std::isfinite(o.f) && o.f > 0))
    throw UsageError(fmt::format("search: f = {} must be positive", o.f));
  if (o.bits.empty() || o.packs.empty()) throw UsageError("search: no b or layout to enumerate");
  for (int b : o.bits)
    if (b < kMinBits || b > kMaxBits) throw UsageError(fmt::format("search: impossible QCP: b = {} outside 1..16", b));
  for (int f = o.fdf_min; f <= fdf_max; ++f) r.fdf.push_back(f);
  for (int d = o.nd_min; d <= nd_max; d += o.nd_step) r.nd.push_back(d);
  if (r.nd.back() != nd_max) r.nd.push_back(nd_max);  // the one-segment (smallest-T) end is always searched
  r.bits = o.bits;
  r.packs = o.packs;
  return r;
}

DecoderPath resolve_bucket_path(DecoderPath p) {
  const bool lanes = impl::SegmentLists::lanes_supported();
  switch (p) {
    case DecoderPath::automatic: return lanes ? DecoderPath::avx512 : DecoderPath::scalar;
    case DecoderPath::scalar: return p;
    case DecoderPath::avx512:
      if (!lanes) throw UsageError("search: the avx512 bucketing needs AVX-512 F/BW/DQ/VL, which this CPU lacks");
      return p;
    case DecoderPath::avx2:
    case DecoderPath::neon: break;
  }
  throw UsageError(fmt::format("search: there is no {} bucketing (scalar, avx512 or auto)", decoder_path_name(p)));
}

// eq. 8 (Σ ‖p − p̂‖ / n) and the largest single distance, in one pass over the joints listed.
void compare(const JointPositions& a, const JointPositions& b, const std::vector<int>& joints, double& def,
             double& max_error) {
  const Eigen::Index n = a.rows();
  double sum = 0, mx = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double* p = a.row(i).data();
    const double* q = b.row(i).data();
    for (int j : joints) {
      const double dx = p[3 * j] - q[3 * j], dy = p[3 * j + 1] - q[3 * j + 1], dz = p[3 * j + 2] - q[3 * j + 2];
      const double e = std::sqrt(dx * dx + dy * dy + dz * dz);
      sum += e;
      mx = std::max(mx, e);
    }
  }
  def = n > 0 ? sum / static_cast<double>(n) : 0.0;
  max_error = mx;
}

}  // namespace

std::size_t budget_of_fraction(double f, std::size_t n, std::size_t m) {
  if (!(std::isfinite(f) && f > 0)) throw UsageError(fmt::format("search: f = {} must be positive", f));
  return static_cast<std::size_t>(std::floor(f * static_cast<double>(raw_bytes(n, m))));  // eq. 6
}

SearchResult select_best(SearchResult r, std::size_t budget_bytes) {
  r.budget_bytes = budget_bytes;
  r.feasible = false;
  const GridPoint* best = nullptr;
  const GridPoint* nearest = nullptr;
  for (GridPoint& p : r.grid) {
    p.feasible = fits(p.file_bytes, r.budget_bytes);
    p.merit = std::pow(static_cast<double>(p.size_bytes), r.gamma) * std::pow(p.def, r.delta);  // eq. 9
    if (p.feasible && (!best || p.merit < best->merit || (p.merit == best->merit && p.size_bytes < best->size_bytes)))
      best = &p;
    if (!nearest || p.size_bytes < nearest->size_bytes ||
        (p.size_bytes == nearest->size_bytes && p.merit < nearest->merit))
      nearest = &p;
  }
  r.feasible = best != nullptr;
  if (best) r.best = *best;
  else if (nearest) r.best = *nearest;
  return r;
}

SearchResult select_best(SearchResult r, double f) {
  const std::size_t budget = budget_of_fraction(f, r.n, r.m);
  r.f = f;
  return select_best(std::move(r), budget);
}

SearchResult qcp_search(const Motion& motion, const SearchOptions& o) {
  const std::size_t n = static_cast<std::size_t>(motion.frames()), m = static_cast<std::size_t>(motion.dofs());
  const Ranges R = ranges_of(o, n, m);
  Params base = o.base;
  base.fdf = 0;
  base.nd = 0;
  base.bits = R.bits.front();
  // Bucketing and reconstruction run in stream column order (sm); FK and DEF in the motion's.
  const bool ordered = base.fdf_order == FdfOrder::level;
  if (motion.columns.size() != m) impl::prepare(motion, base);  // its error for mismatched columns
  const std::vector<std::uint16_t> order = column_order(motion, base.fdf_order);
  const Motion permuted = ordered ? motion_in_order(motion, order) : Motion{};
  const Motion& sm = ordered ? permuted : motion;
  const impl::Prepared pr = impl::prepare(sm, base);
  if (n < 2) throw UsageError(fmt::format("search: {} has {} frame(s); nothing to index", motion.source, n));

  // Original joint positions, once per clip. ASF skeletons take the cached FK (exact columns and
  // bones reused across grid points); others the general one.
  const bool cached = impl::CachedFk::supports(motion.skeleton);
  std::optional<impl::CachedFk> cfk;
  if (cached) cfk.emplace(motion.skeleton, motion.X, ordered ? &order : nullptr);
  const JointPositions original = cached ? cfk->original() : ForwardKinematics(motion.skeleton).positions(motion.X);
  std::vector<int> all_joints(static_cast<std::size_t>(original.cols() / 3));
  for (std::size_t j = 0; j < all_joints.size(); ++j) all_joints[j] = static_cast<int>(j);
  const DecoderPath fk_path = impl::resolve_fk_path(o.fk_path);
  const bool lanes = resolve_bucket_path(o.bucket_path) == DecoderPath::avx512;
  constexpr std::size_t L = impl::SegmentLists::kLanes;

  const std::size_t F = R.fdf.size(), P = R.packs.size(), ND = R.nd.size();
  SearchResult res;
  res.n = n;
  res.m = m;
  res.metres_per_unit = motion.skeleton.metres_per_unit;
  res.gamma = o.gamma;
  res.delta = o.delta;
  res.grid.resize(R.bits.size() * ND * F * P);
  const std::vector<float> x(sm.X.data(), sm.X.data() + n * m);
  const std::size_t rows_total = n - 1;
  // All of d sorted once; each nd splits it into its segments.
  std::vector<impl::Entry> sorted;
  impl::sorted_entries(pr.key.data(), 0, rows_total, m, sorted);
  std::vector<std::uint32_t> row_of(sorted.size());
  for (std::size_t i = 0; i < sorted.size(); ++i) row_of[i] = static_cast<std::uint32_t>(sorted[i].pos / m);
  std::vector<int> levels(pr.level);  // the selective table compares levels only by order
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  std::vector<std::uint32_t> level_rank(m);
  for (std::size_t c = 0; c < m; ++c)
    level_rank[c] = static_cast<std::uint32_t>(std::lower_bound(levels.begin(), levels.end(), pr.level[c]) - levels.begin());
  const long tasks = static_cast<long>(R.bits.size() * ND);
  std::size_t tasks_done = 0;
  std::vector<char> skipped(static_cast<std::size_t>(tasks), 0);

#pragma omp parallel
  {
    ForwardKinematics fk(motion.skeleton);  // not thread-safe: one per thread
    JointPositions pos(cached ? 0 : static_cast<Eigen::Index>(n), original.cols());
    MotionMatrix xhat(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(m));  // stream order
    MotionMatrix xhat_motion(ordered && !cached ? static_cast<Eigen::Index>(n) : 0, static_cast<Eigen::Index>(m));
    std::copy(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(m), xhat.data());
    impl::SegmentLists lists;
    std::vector<std::uint16_t> idx(rows_total * m * (lanes ? L : 1));
    std::vector<float> table;
    impl::FkScratch fk_scratch;
    // The lanes path reconstructs up to L FDFs side by side, each into its own X̂.
    std::vector<MotionMatrix> xhat_lanes(lanes ? L : 0, xhat);

#pragma omp for schedule(dynamic, 1)
    for (long t = 0; t < tasks; ++t) {
      if (o.stop && o.stop()) {
        skipped[static_cast<std::size_t>(t)] = 1;
        continue;
      }
      const std::size_t bi = static_cast<std::size_t>(t) / ND, ni = static_cast<std::size_t>(t) % ND;
      const int bits = R.bits[bi];
      const std::size_t K = std::size_t{1} << bits;
      const std::size_t nd = std::min<std::size_t>(static_cast<std::size_t>(R.nd[ni]), rows_total);
      table.resize(K * (lanes ? L : 1));
      const impl::SegmentLists::Table table_setup{bits, base.lut, pr.weight.data()};
      // DEF of X̂ at grid point fi (its FDF's columns [0, fdf) exact), into every layout's point.
      auto evaluate = [&](const MotionMatrix& xh, std::size_t fi) {
        const std::size_t fdf = static_cast<std::size_t>(R.fdf[fi]);
        double def = 0, max_error = 0;
        if (cached) {
          const impl::FkError e = cfk->error(xh.data(), fdf, fk_path, fk_scratch);
          def = e.sum / static_cast<double>(n);  // eq. 8
          max_error = e.max;
        } else {
          if (ordered)
            for (std::size_t i = 0; i < n; ++i)
              for (std::size_t j = 0; j < m; ++j) xhat_motion.data()[i * m + order[j]] = xh.data()[i * m + j];
          fk.positions(ordered ? xhat_motion : xh, pos);
          compare(original, pos, all_joints, def, max_error);
        }
        for (std::size_t pi = 0; pi < P; ++pi) {
          Shape s;
          s.n = n;
          s.m = m;
          s.fdf = fdf;
          s.bits = bits;
          s.nd = static_cast<std::size_t>(R.nd[ni]);
          s.packed = R.packs[pi];
          s.ordered = ordered;
          GridPoint& g = res.grid[((bi * ND + ni) * F + fi) * P + pi];
          g.fdf = static_cast<int>(fdf);
          g.nd = R.nd[ni];
          g.bits = bits;
          g.packed = s.packed;
          g.size_bytes = size_model(s, kSegmentOverheadBytes);
          g.file_bytes = g.size_bytes + kFileOverheadBytes;
          g.def = def;
          g.max_error = max_error;
        }
      };
      // Every segment's sorted values, once per (b, nd); each FDF drops a column and buckets the rest.
      lists.split(sorted, row_of.data(), pr.d.data(), level_rank.data(), rows_total, m, nd);
      if (lanes) {
        // Lane l's X̂ holds X in the columns below its last FDF (of this task; none before).
        std::size_t exact[L] = {};
        for (std::size_t f0 = 0; f0 < F; f0 += L) {
          const std::size_t count = std::min(L, F - f0);
          std::size_t fdfs[L];
          for (std::size_t l = 0; l < count; ++l) fdfs[l] = static_cast<std::size_t>(R.fdf[f0 + l]);
          for (std::size_t k = 0; k < lists.segments(); ++k) {
            const std::size_t row0 = k * nd, rows = std::min(nd, rows_total - row0);
            std::uint16_t* seg_idx = idx.data() + row0 * m * L;
            lists.build_lanes(k, fdfs, count, table_setup, table.data(), seg_idx);
            for (std::size_t l = 0; l < count; ++l) {
              impl::SegmentRows sr{table.data() + l * K, bits, m, fdfs[l], rows, row0 + 1, x.data(), pr.xu.data(), L,
                                   exact[l]};
              if (base.closed_loop) impl::reconstruct_closed(sr, seg_idx + l, xhat_lanes[l].data());
              else impl::reconstruct_open(sr, seg_idx + l, xhat_lanes[l].data());
            }
          }
          lists.advance(fdfs[0]);
          for (std::size_t l = 0; l < count; ++l) exact[l] = fdfs[l];
          for (std::size_t l = 0; l < count; ++l) evaluate(xhat_lanes[l], f0 + l);
        }
      } else {
        for (std::size_t fi = 0; fi < F; ++fi) {
          const std::size_t fdf = static_cast<std::size_t>(R.fdf[fi]);
          const std::size_t next_fdf = fi + 1 < F ? static_cast<std::size_t>(R.fdf[fi + 1]) : fdf;
          lists.drop_columns_below(fdf);
          for (std::size_t k = 0; k < lists.segments(); ++k) {
            const std::size_t row0 = k * nd, rows = std::min(nd, rows_total - row0);
            std::uint16_t* seg_idx = idx.data() + row0 * m;
            lists.build(k, next_fdf, table_setup, table.data(), seg_idx);
            impl::SegmentRows sr{table.data(), bits, m, fdf, rows, row0 + 1, x.data(), pr.xu.data()};
            if (base.closed_loop) impl::reconstruct_closed(sr, seg_idx, xhat.data());
            else impl::reconstruct_open(sr, seg_idx, xhat.data());
          }
          lists.advance(next_fdf);
          evaluate(xhat, fi);
        }
      }
      if (o.on_progress) {
#pragma omp critical(bap_qcp_progress)
        o.on_progress(++tasks_done, static_cast<std::size_t>(tasks));
      }
    }
  }
  res.tasks_total = static_cast<std::size_t>(tasks);
  if (std::find(skipped.begin(), skipped.end(), 1) != skipped.end()) {
    // A task's F·P points are contiguous in the grid: keep those of the tasks that ran, in order.
    std::vector<GridPoint> kept;
    const std::size_t per_task = F * P;
    for (std::size_t t = 0; t < skipped.size(); ++t) {
      if (skipped[t]) {
        ++res.tasks_skipped;
        continue;
      }
      kept.insert(kept.end(), res.grid.begin() + static_cast<std::ptrdiff_t>(t * per_task),
                  res.grid.begin() + static_cast<std::ptrdiff_t>((t + 1) * per_task));
    }
    res.grid = std::move(kept);
  }
  if (o.budget_bytes == 0) return select_best(std::move(res), o.f);
  res.f = static_cast<double>(o.budget_bytes) / static_cast<double>(raw_bytes(n, m));
  return select_best(std::move(res), o.budget_bytes);
}

std::vector<CurvePoint> def_t_curve(const SearchResult& grid, const std::vector<std::size_t>& budgets) {
  std::vector<CurvePoint> out;
  out.reserve(budgets.size());
  for (std::size_t b : budgets) {
    SearchResult r = select_best(grid, b);
    out.push_back({b, r.feasible, r.best});
  }
  return out;
}

}  // namespace bap::bapindex
