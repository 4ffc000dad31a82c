#include "reports/compare_stats.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace bap::report {
namespace {

constexpr std::size_t kExactMax = 50;

// Standard normal quantile by bisection on erfc: plenty for a confidence level.
double normal_quantile(double p) {
  double lo = -40, hi = 40;
  for (int i = 0; i < 200; ++i) {
    double mid = (lo + hi) / 2;
    if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p) lo = mid;
    else hi = mid;
  }
  return (lo + hi) / 2;
}

std::vector<double> logs_of(std::span<const double> v, const char* which) {
  std::vector<double> out;
  out.reserve(v.size());
  for (double x : v) {
    if (!std::isfinite(x) || !(x > 0))
      throw std::invalid_argument(std::string("sample set ") + which + " holds a value that is not positive and finite");
    out.push_back(std::log(x));
  }
  return out;
}

// P(|T| < x) for Student's t with integer df (Abramowitz & Stegun 26.7.3–4).
double student_t_central(double x, int df) {
  const double theta = std::atan(x / std::sqrt(static_cast<double>(df)));
  const double c = std::cos(theta), sn = std::sin(theta);
  double sum = 0;
  if (df % 2 == 1) {
    if (df > 1) {
      double term = c;
      sum = term;
      for (int k = 3; k <= df - 2; k += 2) sum += (term *= c * c * static_cast<double>(k - 1) / static_cast<double>(k));
    }
    return 2 / M_PI * (theta + sn * sum);
  }
  double term = 1;
  sum = 1;
  for (int k = 2; k <= df - 2; k += 2) sum += (term *= c * c * static_cast<double>(k - 1) / static_cast<double>(k));
  return sn * sum;
}

}  // namespace

double student_t_quantile(double confidence, int df) {
  if (df < 1 || !(confidence > 0 && confidence < 1)) throw std::invalid_argument("student_t_quantile: df ≥ 1, 0 < confidence < 1");
  double lo = 0, hi = 1e6;
  for (int i = 0; i < 200; ++i) {
    const double mid = (lo + hi) / 2;
    if (student_t_central(mid, df) < confidence) lo = mid;
    else hi = mid;
  }
  return (lo + hi) / 2;
}

void widen_by_rounds(ShiftTest& t, std::span<const double> a, std::span<const int> rounds_a, std::span<const double> b,
                     std::span<const int> rounds_b, double confidence) {
  auto round_medians = [](std::span<const double> v, std::span<const int> r) {
    std::map<int, std::vector<double>> by;
    for (std::size_t i = 0; i < v.size() && i < r.size(); ++i) by[r[i]].push_back(v[i]);
    std::vector<double> logs;
    for (auto& [round, values] : by) logs.push_back(std::log(median_of(values)));
    return logs;
  };
  if (a.size() != rounds_a.size() || b.size() != rounds_b.size()) return;
  const std::vector<double> ma = round_medians(a, rounds_a), mb = round_medians(b, rounds_b);
  if (ma.size() < 2 || mb.size() < 2 || !t.ci_low || !t.ci_high) return;
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  const double mean_a = mean(ma), mean_b = mean(mb);
  double ss = 0;
  for (double x : ma) ss += (x - mean_a) * (x - mean_a);
  for (double x : mb) ss += (x - mean_b) * (x - mean_b);
  const int df = static_cast<int>(ma.size() + mb.size()) - 2;
  const double se = std::sqrt(ss / df * (1.0 / static_cast<double>(ma.size()) + 1.0 / static_cast<double>(mb.size())));
  const double half = student_t_quantile(confidence, df) * se;
  widen_interval(t.ci_low, t.ci_high, t.hl_ratio, half);
  t.rounds_half_width = half;
  t.rounds_a = ma.size();
  t.rounds_b = mb.size();
}

void widen_interval(std::optional<double>& lo, std::optional<double>& hi, double estimate, double half) {
  if (!lo || !hi || !(estimate > 0) || !(half > 0)) return;
  lo = estimate * std::exp(-std::hypot(std::log(estimate / *lo), half));
  hi = estimate * std::exp(std::hypot(std::log(*hi / estimate), half));
}

BetweenRunSpread between_run_spread(std::span<const double> log_medians) {
  BetweenRunSpread s;
  s.runs = log_medians.size();
  if (s.runs < 2) return s;
  double mean = 0;
  for (double x : log_medians) mean += x;
  mean /= static_cast<double>(s.runs);
  double ss = 0;
  for (double x : log_medians) ss += (x - mean) * (x - mean);
  s.sd = std::sqrt(ss / static_cast<double>(s.runs - 1));
  return s;
}

double between_run_half_width(const BetweenRunSpread& s, double confidence) {
  if (s.runs < 2) return 0;
  return student_t_quantile(confidence, static_cast<int>(s.runs) - 1) * std::sqrt(2.0) * s.sd;
}

std::optional<std::vector<double>> relative_by_round(std::span<const double> samples, std::span<const int> rounds,
                                                     std::span<const double> reference,
                                                     std::span<const int> reference_rounds) {
  if (rounds.empty() || rounds.size() != samples.size() || reference_rounds.size() != reference.size()) return std::nullopt;
  std::map<int, std::vector<double>> by;
  for (std::size_t i = 0; i < reference.size(); ++i) by[reference_rounds[i]].push_back(reference[i]);
  std::map<int, double> median;
  for (auto& [round, v] : by) median[round] = median_of(v);
  std::vector<double> out;
  out.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    auto m = median.find(rounds[i]);
    if (m == median.end() || !(m->second > 0)) return std::nullopt;
    out.push_back(samples[i] / m->second);
  }
  return out;
}

double median_of(std::vector<double> v) {
  if (v.empty()) throw std::invalid_argument("median of no values");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

std::vector<double> mann_whitney_counts(std::size_t m, std::size_t n) {
  if (m > kExactMax || n > kExactMax) throw std::invalid_argument("exact U distribution: sizes above 50");
  // q-Pascal: [N,k] = [N−1,k−1] + q^k [N−1,k]; additions only, so no cancellation.
  std::vector<std::vector<double>> p(m + 1);
  p[0] = {1.0};
  for (std::size_t big_n = 1; big_n <= m + n; ++big_n) {
    for (std::size_t k = std::min(big_n, m); k >= 1; --k) {
      const std::size_t degree = k * (big_n - k);
      std::vector<double> next(degree + 1, 0.0);
      for (std::size_t i = 0; i < p[k - 1].size() && i <= degree; ++i) next[i] += p[k - 1][i];
      for (std::size_t i = 0; i < p[k].size() && i + k <= degree; ++i) next[i + k] += p[k][i];
      p[k] = std::move(next);
    }
  }
  p[m].resize(m * n + 1, 0.0);
  return p[m];
}

ShiftTest shift_test(std::span<const double> a, std::span<const double> b, double confidence) {
  if (a.empty() || b.empty()) throw std::invalid_argument("shift test needs samples on both sides");
  if (!(confidence > 0 && confidence < 1)) throw std::invalid_argument("confidence must lie in (0, 1)");
  const std::vector<double> la = logs_of(a, "A"), lb = logs_of(b, "B");
  ShiftTest t;
  const std::size_t m = a.size(), n = b.size();
  t.n_a = m;
  t.n_b = n;
  t.median_a = median_of({a.begin(), a.end()});
  t.median_b = median_of({b.begin(), b.end()});
  t.ratio = t.median_b / t.median_a;

  std::vector<double> d;
  d.reserve(m * n);
  double u = 0;
  for (double x : la)
    for (double y : lb) {
      d.push_back(y - x);
      u += y > x ? 1.0 : (y == x ? 0.5 : 0.0);
    }
  std::sort(d.begin(), d.end());
  t.u = u;
  t.hl_ratio = std::exp(median_of(d));

  // Ties over the pooled sample (equal values, not equal logs, decide).
  std::vector<double> pooled(a.begin(), a.end());
  pooled.insert(pooled.end(), b.begin(), b.end());
  std::map<double, std::size_t> tie_counts;
  for (double x : pooled) ++tie_counts[x];
  double tie_term = 0;
  for (const auto& [value, c] : tie_counts) tie_term += std::pow(static_cast<double>(c), 3) - static_cast<double>(c);

  const double mn = static_cast<double>(m) * static_cast<double>(n);
  const double alpha = 1 - confidence;
  long long k = 0;  // 1-based rank of the lower CI bound among the sorted differences
  t.exact = tie_term == 0 && m <= kExactMax && n <= kExactMax;
  if (t.exact) {
    const std::vector<double> counts = mann_whitney_counts(m, n);
    double total = 0;
    for (double c : counts) total += c;
    double below = 0, above = 0;
    const auto ui = static_cast<std::size_t>(u);
    for (std::size_t v = 0; v <= ui; ++v) below += counts[v];
    for (std::size_t v = ui; v < counts.size(); ++v) above += counts[v];
    t.p_value = std::min(1.0, 2 * std::min(below, above) / total);
    // Largest k with P(U ≤ k − 1) ≤ α/2.
    double cum = 0;
    for (std::size_t v = 0; v < counts.size(); ++v) {
      cum += counts[v];
      if (cum / total > alpha / 2) break;
      k = static_cast<long long>(v) + 1;
    }
  } else {
    const double big_n = static_cast<double>(m + n);
    const double var = mn / 12 * ((big_n + 1) - tie_term / (big_n * (big_n - 1)));
    if (var > 0) {
      const double z = (std::fabs(u - mn / 2) - 0.5) / std::sqrt(var);
      t.p_value = std::min(1.0, std::erfc(std::max(z, 0.0) / std::sqrt(2.0)));
    }
    const double sigma = std::sqrt(mn * (big_n + 1) / 12);
    k = static_cast<long long>(std::floor(mn / 2 - normal_quantile(1 - alpha / 2) * sigma + 0.5));
  }
  if (k >= 1 && static_cast<double>(k) <= mn / 2) {
    t.ci_low = std::exp(d[static_cast<std::size_t>(k - 1)]);
    t.ci_high = std::exp(d[d.size() - static_cast<std::size_t>(k)]);
  }
  return t;
}

std::string_view to_string(Verdict v) {
  switch (v) {
    case Verdict::faster: return "faster";
    case Verdict::slower: return "slower";
    case Verdict::same: return "same";
    case Verdict::state: return "state";
    case Verdict::unknown: break;
  }
  return "unknown";
}

Verdict verdict_of(const ShiftTest& t, double threshold) { return verdict_of(t.ci_low, t.ci_high, threshold); }

Verdict verdict_beyond(std::optional<double> ci_low, std::optional<double> ci_high, double reach) {
  if (!ci_low || !ci_high) return Verdict::unknown;
  if (std::log(*ci_low) > reach) return Verdict::slower;
  if (std::log(*ci_high) < -reach) return Verdict::faster;
  return Verdict::same;
}

bool excludes_one_within_floor(std::optional<double> ci_low, std::optional<double> ci_high, double threshold) {
  return ci_low && ci_high && (*ci_low > 1 || *ci_high < 1) && verdict_of(ci_low, ci_high, threshold) == Verdict::same;
}

AdjustedRatio adjust_by(const ShiftTest& cell, const ShiftTest& reference) {
  AdjustedRatio r;
  r.ratio = cell.hl_ratio / reference.hl_ratio;
  if (!cell.ci_low || !cell.ci_high || !reference.ci_low || !reference.ci_high) return r;
  const double cell_lo = std::log(cell.hl_ratio / *cell.ci_low), cell_hi = std::log(*cell.ci_high / cell.hl_ratio);
  const double ref_lo = std::log(reference.hl_ratio / *reference.ci_low),
               ref_hi = std::log(*reference.ci_high / reference.hl_ratio);
  r.ci_low = r.ratio * std::exp(-std::hypot(cell_lo, ref_hi));
  r.ci_high = r.ratio * std::exp(std::hypot(cell_hi, ref_lo));
  return r;
}

}  // namespace bap::report
