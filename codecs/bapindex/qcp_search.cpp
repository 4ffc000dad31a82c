// QCP search (sec. 4.3). One task per (b, nd): the segments are sorted once, then every FDF is
// bucketed by a linear pass over the sorted values, reconstructed exactly as the decoder would,
// and compared by FK against the original positions, which are computed once per clip.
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
#include "codecs/common/error.h"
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
  if (!(std::isfinite(o.f) && o.f > 0)) throw UsageError(fmt::format("search: f = {} must be positive", o.f));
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

constexpr double kDeg = M_PI / 180.0;

// sin, cos (radians) of X̂'s rotation columns ≥ fdf over one segment, by angle addition instead of
// one sincos per value: X̂[i] = fl(X̂[i−1] + t) = X̂[i−1] + t + ε with ε the float rounding (exact in
// double), and sin/cos(t + ε) = (sin t, cos t)·(1 − ε²/2) ± (cos t, sin t)·ε (ε < 1e-6 rad). The row
// before the segment is computed exactly, so drift stays within one segment (≈ 1e-14).
struct AngleTracker {
  std::vector<double> table_sc;  // 2^b × 2
  // xhat, idx in stream column order; sc written at motion column dst[c] of stream column c.
  void segment(const float* xhat, const std::uint16_t* idx, const float* table, int bits, std::size_t x_row0,
               std::size_t rows, std::size_t m, std::size_t fdf, const std::vector<int>& rot_cols,
               const std::uint16_t* dst, double* sc) {
    const std::size_t K = std::size_t{1} << bits;
    table_sc.resize(2 * K);
    for (std::size_t k = 0; k < K; ++k) {
      const double a = static_cast<double>(table[k]) * kDeg;
      table_sc[2 * k] = std::sin(a);
      table_sc[2 * k + 1] = std::cos(a);
    }
    const std::size_t first = static_cast<std::size_t>(
        std::lower_bound(rot_cols.begin(), rot_cols.end(), static_cast<int>(fdf)) - rot_cols.begin());
    {
      const float* x = xhat + x_row0 * m;
      double* o = sc + x_row0 * m * 2;
      for (std::size_t q = first; q < rot_cols.size(); ++q) {
        const std::size_t c = static_cast<std::size_t>(rot_cols[q]);
        const double a = static_cast<double>(x[c]) * kDeg;
        o[2 * dst[c]] = std::sin(a);
        o[2 * dst[c] + 1] = std::cos(a);
      }
    }
    for (std::size_t r = 0; r < rows; ++r) {
      const std::size_t i = x_row0 + 1 + r;
      const float* x = xhat + i * m;
      const float* xp = x - m;
      const double* p = sc + (i - 1) * m * 2;
      double* o = sc + i * m * 2;
      const std::uint16_t* k = idx + r * m;
      for (std::size_t q = first; q < rot_cols.size(); ++q) {
        const std::size_t c = static_cast<std::size_t>(rot_cols[q]);
        const double t = static_cast<double>(table[k[c]]);
        const double eps = ((static_cast<double>(x[c]) - static_cast<double>(xp[c])) - t) * kDeg;
        const double st = table_sc[2 * k[c]], ct = table_sc[2 * k[c] + 1];
        const double h = 1.0 - 0.5 * eps * eps;
        const double sd = st * h + ct * eps, cd = ct * h - st * eps;
        const std::size_t u = dst[c];
        o[2 * u] = p[2 * u] * cd + p[2 * u + 1] * sd;
        o[2 * u + 1] = p[2 * u + 1] * cd - p[2 * u] * sd;
      }
    }
  }
};

}  // namespace

SearchResult select_best(SearchResult r, double f) {
  if (!(std::isfinite(f) && f > 0)) throw UsageError(fmt::format("search: f = {} must be positive", f));
  r.f = f;
  r.budget_bytes = static_cast<std::size_t>(std::floor(f * static_cast<double>(raw_bytes(r.n, r.m))));  // eq. 6
  r.feasible = false;
  const GridPoint* best = nullptr;
  const GridPoint* nearest = nullptr;
  for (GridPoint& p : r.grid) {
    p.feasible = p.size_bytes <= r.budget_bytes;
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
  const int J = static_cast<int>(original.cols() / 3);
  std::vector<int> rot_cols;
  for (std::size_t c = 0; c < m; ++c)
    if (is_rotation(sm.columns[c].dof)) rot_cols.push_back(static_cast<int>(c));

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
  const long tasks = static_cast<long>(R.bits.size() * ND);
  std::size_t tasks_done = 0;
  std::vector<char> skipped(static_cast<std::size_t>(tasks), 0);

#pragma omp parallel
  {
    ForwardKinematics fk(motion.skeleton);  // not thread-safe: one per thread
    JointPositions pos(static_cast<Eigen::Index>(n), original.cols());
    MotionMatrix xhat(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(m));  // stream order
    MotionMatrix xhat_motion(ordered ? static_cast<Eigen::Index>(n) : 0, static_cast<Eigen::Index>(m));
    std::copy(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(m), xhat.data());
    std::vector<impl::Entry> sorted;
    std::vector<impl::Entry> seg_entries;
    std::vector<std::size_t> seg_begin;
    std::vector<std::uint32_t> seg_groups, groups_tmp;
    std::vector<std::uint16_t> idx(rows_total * m);
    std::vector<float> table;
    std::vector<double> fk_scratch;
    std::vector<double> sc_hat(cached ? n * m * 2 : 0);
    AngleTracker tracker;
    std::vector<int> joints;

#pragma omp for schedule(dynamic, 1)
    for (long t = 0; t < tasks; ++t) {
      if (o.stop && o.stop()) {
        skipped[static_cast<std::size_t>(t)] = 1;
        continue;
      }
      const std::size_t bi = static_cast<std::size_t>(t) / ND, ni = static_cast<std::size_t>(t) % ND;
      const int bits = R.bits[bi];
      const std::size_t nd = std::min<std::size_t>(static_cast<std::size_t>(R.nd[ni]), rows_total);
      const std::size_t segs = (rows_total + nd - 1) / nd;
      table.resize(std::size_t{1} << bits);
      // Angle addition pays when the tables' sincos are fewer than the values': 2^b per segment.
      const bool track = cached && (segs << bits) * 4 <= rows_total * rot_cols.size();
      // Sorted values of every segment, once per (b, nd): each FDF filters them in a linear pass.
      sorted.resize(rows_total * m);
      seg_begin.assign(segs + 1, 0);
      seg_groups.resize(segs * (m + 1));
      for (std::size_t k = 0; k < segs; ++k) {
        const std::size_t row0 = k * nd, rows = std::min(nd, rows_total - row0);
        impl::sorted_entries(pr.key.data(), row0, rows, m, seg_entries);
        std::copy(seg_entries.begin(), seg_entries.end(), sorted.begin() + static_cast<std::ptrdiff_t>(row0 * m));
        seg_begin[k + 1] = (row0 + rows) * m;
        impl::distinct_keys_by_fdf(seg_entries, m, groups_tmp);
        std::copy(groups_tmp.begin(), groups_tmp.end(), seg_groups.begin() + static_cast<std::ptrdiff_t>(k * (m + 1)));
      }
      for (std::size_t fi = 0; fi < F; ++fi) {
        const std::size_t fdf = static_cast<std::size_t>(R.fdf[fi]);
        for (std::size_t k = 0; k < segs; ++k) {
          const std::size_t row0 = k * nd, rows = std::min(nd, rows_total - row0);
          impl::SegmentInput in{std::span<const impl::Entry>(sorted.data() + seg_begin[k], seg_begin[k + 1] - seg_begin[k]),
                                fdf, bits, base.lut, pr.d.data() + row0 * m, pr.level.data(), pr.weight.data(),
                                true, rows * (m - fdf), seg_groups[k * (m + 1) + fdf]};
          std::uint16_t* seg_idx = idx.data() + row0 * m;
          impl::build_table(in, table.data(), seg_idx);
          impl::SegmentRows sr{table.data(), bits, m, fdf, rows, row0 + 1, x.data(), pr.xu.data()};
          if (base.closed_loop) impl::reconstruct_closed(sr, seg_idx, xhat.data());
          else impl::reconstruct_open(sr, seg_idx, xhat.data());
          if (track)
            tracker.segment(xhat.data(), seg_idx, table.data(), bits, row0, rows, m, fdf, rot_cols, order.data(),
                            sc_hat.data());
        }
        if (ordered)
          for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = 0; j < m; ++j) xhat_motion.data()[i * m + order[j]] = xhat.data()[i * m + j];
        const MotionMatrix& xm = ordered ? xhat_motion : xhat;
        joints.clear();
        for (int j = 0; j < J; ++j)
          if (!cached || !cfk->joint_exact(j, fdf)) joints.push_back(j);
        if (cached) cfk->positions(xm.data(), fdf, pos, fk_scratch, track ? sc_hat.data() : nullptr);
        else fk.positions(xm, pos);
        double def = 0, max_error = 0;
        compare(original, pos, joints, def, max_error);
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
          g.def = def;
          g.max_error = max_error;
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
  return select_best(std::move(res), o.f);
}

std::vector<CurvePoint> def_t_curve(const SearchResult& grid, const std::vector<double>& fs) {
  std::vector<CurvePoint> out;
  out.reserve(fs.size());
  for (double f : fs) {
    SearchResult r = select_best(grid, f);
    out.push_back({f, r.feasible, r.best});
  }
  return out;
}

}  // namespace bap::bapindex
