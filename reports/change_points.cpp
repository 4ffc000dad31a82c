#include "reports/change_points.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "reports/stats.h"

namespace bap::report {
namespace {

double dist(double a, double b, double alpha) {
  const double d = std::fabs(a - b);
  return alpha == 1.0 ? d : std::pow(d, alpha);
}

// splitmix64: the permutations are the same on every platform and standard library (std::shuffle's
// algorithm is not specified).
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }  // bias < n / 2^64
};

// Sorted, and thinned to `cap` samples at the quantiles (k + ½) / cap.
std::vector<double> thin(std::vector<double> v, std::size_t cap) {
  std::sort(v.begin(), v.end());
  if (cap == 0 || v.size() <= cap) return v;
  std::vector<double> out(cap);
  const double n = static_cast<double>(v.size()), m = static_cast<double>(cap);
  for (std::size_t k = 0; k < cap; ++k)
    out[k] = v[std::min(v.size() - 1, static_cast<std::size_t>((static_cast<double>(k) + 0.5) / m * n))];
  return out;
}

struct Series {
  std::vector<double> x;          // every (thinned) sample, group after group
  std::vector<std::size_t> start;  // start[g]: x's index of group g's first sample; start[G] = x.size()
  std::vector<double> d;          // d[i * T + j] = |x_i − x_j|^alpha
  std::size_t t = 0;
  double at(std::size_t i, std::size_t j) const { return d[i * t + j]; }
};

struct Split {
  double q = -INFINITY;
  std::size_t group = 0;  // first group of the right side
};

// The best split of groups [gs, ge) with the samples at positions start[gs].. in the order `idx` (the
// identity, or a permutation of the segment's positions). rs[p]: the sum of p's distances to every
// sample of the segment, which no permutation within it changes.
Split best_split(const Series& s, std::size_t gs, std::size_t ge, const std::vector<std::size_t>& idx,
                 const std::vector<double>& rs) {
  Split best;
  const std::size_t base = s.start[gs], len = s.start[ge] - base;
  double total = 0;
  for (std::size_t k = 0; k < len; ++k) total += rs[idx[k]];
  total /= 2;  // Σ_{i<j} over the segment
  double within_left = 0, row_left = 0;
  std::size_t c = 0;  // samples on the left so far
  for (std::size_t g = gs + 1; g < ge; ++g) {
    const std::size_t until = s.start[g] - base;
    for (; c < until; ++c) {
      const std::size_t p = idx[c];
      for (std::size_t i = 0; i < c; ++i) within_left += s.at(p, idx[i]);
      row_left += rs[p];
    }
    const double n = static_cast<double>(c), m = static_cast<double>(len - c);
    const double cross = row_left - 2 * within_left;
    const double within_right = total - within_left - cross;
    double e = 2 * cross / (n * m);
    if (c >= 2) e -= within_left / (n * (n - 1) / 2);
    if (len - c >= 2) e -= within_right / (m * (m - 1) / 2);
    const double q = n * m / (n + m) * e;
    if (q > best.q) best = {q, g};
  }
  return best;
}

}  // namespace

double energy_divergence(std::span<const double> x, std::span<const double> y, double alpha) {
  if (x.empty() || y.empty()) throw std::invalid_argument("energy_divergence: an empty sample");
  double cross = 0, wx = 0, wy = 0;
  for (double a : x)
    for (double b : y) cross += dist(a, b, alpha);
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t k = i + 1; k < x.size(); ++k) wx += dist(x[i], x[k], alpha);
  for (std::size_t i = 0; i < y.size(); ++i)
    for (std::size_t k = i + 1; k < y.size(); ++k) wy += dist(y[i], y[k], alpha);
  const double n = static_cast<double>(x.size()), m = static_cast<double>(y.size());
  double e = 2 * cross / (n * m);
  if (x.size() >= 2) e -= wx / (n * (n - 1) / 2);
  if (y.size() >= 2) e -= wy / (m * (m - 1) / 2);
  return e;
}

double e_divisive_statistic(std::span<const double> x, std::span<const double> y, double alpha) {
  const double n = static_cast<double>(x.size()), m = static_cast<double>(y.size());
  return n * m / (n + m) * energy_divergence(x, y, alpha);
}

std::vector<ChangePoint> e_divisive(const std::vector<std::vector<double>>& groups, const ChangePointOptions& o) {
  if (!(o.alpha > 0 && o.alpha < 2)) throw std::invalid_argument("e_divisive: alpha must lie in (0, 2)");
  for (const auto& g : groups) {
    if (g.empty()) throw std::invalid_argument("e_divisive: an empty group");
    for (double v : g) {
      if (!std::isfinite(v)) throw std::invalid_argument("e_divisive: a non-finite value");
      if (o.log_scale && !(v > 0)) throw std::invalid_argument("e_divisive: a value <= 0 on a log scale");
    }
  }
  const std::size_t ng = groups.size();
  if (ng < 2) return {};

  Series s;
  std::size_t cap = o.max_samples_per_group;
  if (o.max_samples_total > 0) {
    const std::size_t share = std::max<std::size_t>(1, o.max_samples_total / ng);
    cap = cap == 0 ? share : std::min(cap, share);
  }
  for (const auto& g : groups) {
    s.start.push_back(s.x.size());
    for (double v : thin(g, cap)) s.x.push_back(o.log_scale ? std::log(v) : v);
  }
  s.start.push_back(s.x.size());
  s.t = s.x.size();
  s.d.resize(s.t * s.t);
  for (std::size_t i = 0; i < s.t; ++i)
    for (std::size_t j = 0; j < s.t; ++j) s.d[i * s.t + j] = dist(s.x[i], s.x[j], o.alpha);

  std::vector<std::size_t> cuts = {0, ng};  // segment boundaries in groups, sorted
  std::vector<ChangePoint> found;
  std::vector<double> rs(s.t);
  Rng rng{o.seed};
  for (;;) {
    // Each segment's row sums (within the segment) and its best split.
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      const std::size_t a = s.start[cuts[k]], b = s.start[cuts[k + 1]];
      for (std::size_t p = a; p < b; ++p) {
        double r = 0;
        for (std::size_t j = a; j < b; ++j) r += s.at(p, j);
        rs[p] = r;
      }
    }
    auto identity = [&](std::size_t k) {
      const std::size_t a = s.start[cuts[k]], len = s.start[cuts[k + 1]] - a;
      std::vector<std::size_t> v(len);
      for (std::size_t i = 0; i < len; ++i) v[i] = a + i;
      return v;
    };
    Split best;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      if (cuts[k + 1] - cuts[k] < 2) continue;
      const Split sp = best_split(s, cuts[k], cuts[k + 1], identity(k), rs);
      if (sp.q > best.q) best = sp;
    }
    if (!std::isfinite(best.q)) break;  // no segment of two groups left

    // Permutation test: shuffle the samples within each segment, take the largest best split over all
    // segments (the statistic the search maximised), and count those at least as large.
    std::size_t as_large = 0;
    const double tol = 1e-12 * std::max(1.0, std::fabs(best.q));
    for (std::size_t r = 0; r < o.permutations; ++r) {
      double top = -INFINITY;
      for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
        if (cuts[k + 1] - cuts[k] < 2) continue;
        std::vector<std::size_t> seg_idx = identity(k);
        for (std::size_t i = seg_idx.size(); i > 1; --i) std::swap(seg_idx[i - 1], seg_idx[rng.below(i)]);
        top = std::max(top, best_split(s, cuts[k], cuts[k + 1], seg_idx, rs).q);
      }
      if (top >= best.q - tol) ++as_large;
    }
    const double p = static_cast<double>(as_large + 1) / static_cast<double>(o.permutations + 1);
    if (p > o.max_p) break;
    ChangePoint cp;
    cp.group = best.group;
    cp.q = best.q;
    cp.p_value = p;
    found.push_back(cp);
    cuts.insert(std::upper_bound(cuts.begin(), cuts.end(), best.group), best.group);
  }

  std::sort(found.begin(), found.end(), [](const ChangePoint& a, const ChangePoint& b) { return a.group < b.group; });
  // Medians of the final segments either side, from every sample (not the thinned ones).
  for (ChangePoint& cp : found) {
    const auto it = std::lower_bound(cuts.begin(), cuts.end(), cp.group);
    const std::size_t lo = *(it - 1), hi = *(it + 1);
    std::vector<double> before, after;
    for (std::size_t g = lo; g < cp.group; ++g) before.insert(before.end(), groups[g].begin(), groups[g].end());
    for (std::size_t g = cp.group; g < hi; ++g) after.insert(after.end(), groups[g].begin(), groups[g].end());
    cp.median_before = stats::median(before);
    cp.median_after = stats::median(after);
    cp.ratio = cp.median_before != 0 ? cp.median_after / cp.median_before : INFINITY;
    const double shift = cp.ratio >= 1 ? cp.ratio - 1 : (cp.ratio > 0 ? 1 / cp.ratio - 1 : INFINITY);
    cp.below_floor = shift < o.min_magnitude;
  }
  return found;
}

}  // namespace bap::report
