#include "reports/duet_stats.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

namespace bap::report {
namespace {

// Regularized incomplete beta I_x(a, b) by its continued fraction (modified Lentz), for the t tail.
double incomplete_beta(double x, double a, double b) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double lbeta = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b);
  const double front = std::exp(lbeta + a * std::log(x) + b * std::log1p(-x));
  auto cf = [](double x, double a, double b) {
    constexpr double tiny = 1e-300;
    double c = 1, d = 1 - (a + b) * x / (a + 1);
    d = 1 / (std::fabs(d) < tiny ? tiny : d);
    double h = d;
    for (int m = 1; m <= 300; ++m) {
      const double m2 = 2.0 * m;
      double aa = m * (b - m) * x / ((a + m2 - 1) * (a + m2));
      d = 1 + aa * d;
      c = 1 + aa / c;
      d = 1 / (std::fabs(d) < tiny ? tiny : d);
      c = std::fabs(c) < tiny ? tiny : c;
      h *= d * c;
      aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1));
      d = 1 + aa * d;
      c = 1 + aa / c;
      d = 1 / (std::fabs(d) < tiny ? tiny : d);
      c = std::fabs(c) < tiny ? tiny : c;
      const double del = d * c;
      h *= del;
      if (std::fabs(del - 1) < 1e-14) break;
    }
    return h;
  };
  // The fraction converges for x < (a + 1) / (a + b + 2); use the symmetry beyond it.
  if (x < (a + 1) / (a + b + 2)) return front * cf(x, a, b) / a;
  return 1 - front * cf(1 - x, b, a) / b;
}

double mean_of(std::span<const double> v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// max_k |Σ_{i<k}(x_i − x̄)| over 1 ≤ k < n, and the k where it is reached.
std::pair<double, std::size_t> cusum_max(std::span<const double> x, double mean) {
  double s = 0, best = -1;
  std::size_t at = 0;
  for (std::size_t k = 1; k < x.size(); ++k) {
    s += x[k - 1] - mean;
    if (std::fabs(s) > best) {
      best = std::fabs(s);
      at = k;
    }
  }
  return {best, at};
}

}  // namespace

double student_t_two_sided_p(double t, int df) {
  if (df < 1 || !std::isfinite(t)) return std::isfinite(t) ? 1.0 : 0.0;
  const double v = static_cast<double>(df);
  return incomplete_beta(v / (v + t * t), v / 2, 0.5);
}

PairedInterval paired_interval(std::span<const double> d, double confidence) {
  PairedInterval p;
  p.rounds = d.size();
  if (d.empty()) return p;
  p.mean_log = mean_of(d);
  p.ratio = std::exp(p.mean_log);
  if (d.size() < 2) return p;
  double ss = 0;
  for (double x : d) ss += (x - p.mean_log) * (x - p.mean_log);
  p.sd_log = std::sqrt(ss / static_cast<double>(d.size() - 1));
  const double se = p.sd_log / std::sqrt(static_cast<double>(d.size()));
  const int df = static_cast<int>(d.size()) - 1;
  p.half_width = student_t_quantile(confidence, df) * se;
  p.ci_low = std::exp(p.mean_log - p.half_width);
  p.ci_high = std::exp(p.mean_log + p.half_width);
  p.p_value = se > 0 ? student_t_two_sided_p(p.mean_log / se, df) : (p.mean_log == 0 ? 1.0 : 0.0);
  return p;
}

ChangePoint change_point(std::span<const double> x, double min_step, double alpha, int permutations,
                         std::uint64_t seed) {
  ChangePoint cp;
  if (x.size() < 8) return cp;
  cp.tested = true;
  const double mean = mean_of(x);
  const auto [observed, at] = cusum_max(x, mean);
  cp.at = at;
  cp.before = mean_of(x.subspan(0, at));
  cp.after = mean_of(x.subspan(at));
  if (!(observed > 0)) return cp;  // a constant series has no step
  std::vector<double> shuffled(x.begin(), x.end());
  std::mt19937_64 rng(seed);
  int as_large = 0;
  for (int k = 0; k < permutations; ++k) {
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    // ≥ with a relative tolerance: ties in floating point count against the step.
    if (cusum_max(shuffled, mean).first >= observed * (1 - 1e-12)) ++as_large;
  }
  cp.p_value = (1.0 + as_large) / (1.0 + permutations);
  cp.found = cp.p_value < alpha && std::fabs(cp.after - cp.before) >= min_step;
  return cp;
}

DuetVerdict duet_verdict(const PairedInterval& p, const ChangePoint& cp, double floor_log) {
  DuetVerdict v;
  if (p.rounds < 3 || !p.ci_low) {
    v.note = fmt::format("too few rounds for an interval ({})", p.rounds);
    return v;
  }
  if (cp.found) {
    v.note = fmt::format("the paired ratio moved during the run: {:.4f} before round {}, {:.4f} from it on "
                         "(change-point p = {:.3g})",
                         std::exp(cp.before), cp.at + 1, std::exp(cp.after), cp.p_value);
    return v;
  }
  v.verdict = verdict_beyond(p.ci_low, p.ci_high, floor_log);
  if (v.verdict == Verdict::same && (*p.ci_low > 1 || *p.ci_high < 1))
    v.note = fmt::format("the interval excludes 1 but not the {:.1f} % noise floor", std::expm1(floor_log) * 100);
  return v;
}

double noise_floor_of(const PairedInterval& aa, double minimum) {
  if (!aa.ci_low) return minimum;
  return std::max({minimum, std::fabs(std::log(*aa.ci_low)), std::fabs(std::log(*aa.ci_high))});
}

}  // namespace bap::report
