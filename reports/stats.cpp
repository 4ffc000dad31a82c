#include "reports/stats.h"

#include <algorithm>
#include <cmath>

namespace bap::stats {
namespace {

double median_sorted(const std::vector<double>& v) {
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

// log P(Bin(n, 1/2) = k)
double log_binomial_half(std::size_t n, std::size_t k) {
  const double N = static_cast<double>(n), K = static_cast<double>(k);
  return std::lgamma(N + 1) - std::lgamma(K + 1) - std::lgamma(N - K + 1) - N * std::log(2.0);
}

}  // namespace

std::optional<double> Summary::median_ci95_relative() const {
  if (!median_ci95_half || median == 0) return std::nullopt;
  return *median_ci95_half / std::abs(median);
}

std::size_t median_ci95_rank(std::size_t n) {
  // The largest l with P(B ≤ l − 1) ≤ 0.025, so that [x_(l), x_(n+1−l)] covers the median with ≥ 95 %.
  double cdf = 0;  // P(B ≤ k)
  std::size_t l = 0;
  for (std::size_t k = 0; 2 * k < n; ++k) {
    cdf += std::exp(log_binomial_half(n, k));
    if (cdf > 0.025) break;
    l = k + 1;
  }
  return l;
}

double median(std::span<const double> samples) {
  if (samples.empty()) return 0;
  std::vector<double> v(samples.begin(), samples.end());
  std::sort(v.begin(), v.end());
  return median_sorted(v);
}

Summary summarize(std::span<const double> samples) {
  Summary s;
  s.n = samples.size();
  if (s.n == 0) return s;
  std::vector<double> v(samples.begin(), samples.end());
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = median_sorted(v);
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n >= 2) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.stddev = std::sqrt(ss / static_cast<double>(s.n - 1));
  }
  s.cv = s.mean != 0 ? s.stddev / std::abs(s.mean) : 0;
  std::vector<double> dev(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) dev[i] = std::abs(v[i] - s.median);
  std::sort(dev.begin(), dev.end());
  s.mad = median_sorted(dev);
  if (const std::size_t l = median_ci95_rank(s.n); l > 0) {
    s.median_ci95_low = v[l - 1];
    s.median_ci95_high = v[s.n - l];
    s.median_ci95_half = 0.5 * (*s.median_ci95_high - *s.median_ci95_low);
  }
  return s;
}

bool median_converged(std::span<const double> samples, double relative, std::size_t min_n) {
  if (samples.size() < std::max<std::size_t>(min_n, 6)) return false;
  const auto rel = summarize(samples).median_ci95_relative();
  if (!rel) return summarize(samples).median_ci95_half.value_or(1) == 0;  // all equal to a zero median
  return *rel <= relative;
}

bool warm(std::span<const double> samples, std::size_t k, double relative) {
  if (k == 0 || samples.size() < 2 * k) return false;
  const double last = median(samples.last(k));
  const double before = median(samples.subspan(samples.size() - 2 * k, k));
  if (before == 0) return last == 0;
  return std::abs(last - before) < relative * std::abs(before);
}

}  // namespace bap::stats
