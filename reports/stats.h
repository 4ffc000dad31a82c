#pragma once
// Summary statistics of repeated measurements (no codec or meter types: plain numbers).
// The median's 95 % confidence interval is the distribution-free order-statistic interval:
// [x_(l), x_(n+1-l)] with the largest l such that P(Bin(n, 1/2) < l) ≤ 2.5 % (exact binomial).
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace bap::stats {

struct Summary {
  std::size_t n = 0;
  double min = 0, max = 0, median = 0, mean = 0;
  double mad = 0;     // median absolute deviation from the median (unscaled)
  double stddev = 0;  // sample standard deviation (n − 1); 0 when n < 2
  double cv = 0;      // stddev / mean; 0 when the mean is 0
  // Half the width of the median's 95 % interval, (x_(n+1-l) − x_(l)) / 2; empty when n < 6
  // (with fewer samples no order-statistic interval reaches 95 %).
  std::optional<double> median_ci95_half;
  std::optional<double> median_ci95_low, median_ci95_high;
  // median_ci95_half / median; empty when the interval is or the median is 0.
  std::optional<double> median_ci95_relative() const;
};

Summary summarize(std::span<const double> samples);

// The 1-based rank l of the lower bound of the median's 95 % interval for n samples (0 when n < 6).
std::size_t median_ci95_rank(std::size_t n);

// Median of a sample (copying); 0 for an empty one.
double median(std::span<const double> samples);

// True once the median's 95 % half-width is at most `relative` of the median (and n ≥ min_n).
bool median_converged(std::span<const double> samples, double relative, std::size_t min_n = 6);

// Warm-up rule: stable once the median of the last k samples differs from the median of the k before
// them by less than `relative` of the latter.
bool warm(std::span<const double> samples, std::size_t k, double relative);

}  // namespace bap::stats
