#pragma once
// The statistics behind `bapbench compare`: a two-sided Mann–Whitney U test between two sample sets and
// the Hodges–Lehmann estimate of their ratio with its distribution-free (Moses) confidence interval, all on
// log values, so a shift is a ratio. As Google Benchmark's compare.py, a rank test: no normality assumed.
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace bap::report {

struct ShiftTest {
  std::size_t n_a = 0, n_b = 0;
  double median_a = 0, median_b = 0;
  double ratio = 0;            // median_b / median_a
  double hl_ratio = 0;         // exp(median over all pairs of log b_j − log a_i): Hodges–Lehmann
  // The confidence interval of the B/A ratio (Moses: order statistics of the pairwise log differences).
  // Empty when the samples are too few for the confidence level (e.g. 3 against 3 at 95 %).
  std::optional<double> ci_low, ci_high;
  // Where both sides were timed in rounds (tables --decode-rounds): the half-width on log ratios that the
  // spread between the rounds' medians adds, and the rounds counted; the interval above includes it.
  std::optional<double> rounds_half_width;
  std::size_t rounds_a = 0, rounds_b = 0;
  double u = 0;                // U of B: #{b_j > a_i} + ½ #{b_j = a_i}
  double p_value = 1;          // two-sided
  bool exact = false;          // p and CI from the exact null distribution (no ties, n ≤ 50); else normal
};

// Both sets must hold positive, finite values (costs per frame); throws std::invalid_argument otherwise.
ShiftTest shift_test(std::span<const double> a, std::span<const double> b, double confidence = 0.95);

// Rounds as the units: the samples pool moments seconds apart (and data placed anew), and those differ
// by more than samples of one moment. With ≥ 2 rounds on each side, the difference of the mean log round
// medians has a standard error from their pooled variance; its Student-t half-width (df = K_a + K_b − 2)
// is added in quadrature to each side of the interval. Round labels align with the samples.
void widen_by_rounds(ShiftTest& t, std::span<const double> a, std::span<const int> rounds_a, std::span<const double> b,
                     std::span<const int> rounds_b, double confidence = 0.95);

// How far one run's log median of a cell lies from another's on this machine, learned from runs of one binary
// ("A/A" runs): the sample standard deviation of their log medians, K of them. Within a run the intervals
// cannot see this shift (measured on this project's VM: the 33 fps forward-jump mpeg4-fast cell at 1.13×
// between two runs of one binary, outside both runs' intervals).
struct BetweenRunSpread {
  std::size_t runs = 0;
  double sd = 0;
};
BetweenRunSpread between_run_spread(std::span<const double> log_medians);
// The half-width on a log ratio of two new runs that the spread allows: t(K − 1) · √2 · sd (a prediction
// interval for a difference of two run effects); 0 with fewer than 2 runs.
double between_run_half_width(const BetweenRunSpread& s, double confidence = 0.95);
// Widens [lo, hi] around `estimate` by `half` on the log scale, in quadrature with each side's half-width.
void widen_interval(std::optional<double>& lo, std::optional<double>& hi, double estimate, double half);

// Two-sided Student-t quantile: P(|T| ≤ q) = confidence for `df` degrees of freedom (df ≥ 1).
double student_t_quantile(double confidence, int df);

// `state`: a row that measures the machine (the speed probe), reported as its state, never judged.
enum class Verdict { faster, slower, same, unknown, state };
std::string_view to_string(Verdict v);

// `slower` when the whole CI lies above 1 + threshold, `faster` when it lies below 1 / (1 + threshold),
// `unknown` without a CI, else `same`: a difference is claimed only where the interval clears the noise
// floor, not where just the estimate does. (Two back-to-back default runs of one binary here, 60 cells:
// a Hodges–Lehmann ratio of 0.969 [0.938, 0.9996] was `faster` under the estimate rule; a shift between
// runs that no run's own spread shows is what the floor stands for.)
Verdict verdict_of(const ShiftTest& t, double threshold);
// The same rule on any interval; `reach` is the log of the floor's factor (log1p(threshold)).
Verdict verdict_beyond(std::optional<double> ci_low, std::optional<double> ci_high, double reach);
inline Verdict verdict_of(std::optional<double> ci_low, std::optional<double> ci_high, double threshold) {
  return verdict_beyond(ci_low, ci_high, std::log1p(threshold));
}
// The interval excludes 1 but not the floor: a likely shift too small to claim (compare notes it).
bool excludes_one_within_floor(std::optional<double> ci_low, std::optional<double> ci_high, double threshold);

// A cell's ratio divided by a reference's (the machine-speed probe timed beside it), with the interval
// of the quotient: on log ratios the lower half-width is √(cell's lower² + reference's upper²) and the
// upper one alike, as for independent errors. No interval when either side has none.
struct AdjustedRatio {
  double ratio = 0;
  std::optional<double> ci_low, ci_high;
};
AdjustedRatio adjust_by(const ShiftTest& cell, const ShiftTest& reference);

// Each sample divided by the median of the reference's samples of the same round (the speed probe timed
// beside it at that moment), so a moment's machine speed leaves the quotient. Empty when either has no
// round labels, or a round of the samples has no reference samples.
std::optional<std::vector<double>> relative_by_round(std::span<const double> samples, std::span<const int> rounds,
                                                     std::span<const double> reference,
                                                     std::span<const int> reference_rounds);

// Exact null distribution of U for sample sizes m and n without ties: counts of U = 0..m·n
// (coefficients of the Gaussian binomial [m+n choose m]_q). m, n ≤ 50.
std::vector<double> mann_whitney_counts(std::size_t m, std::size_t n);

double median_of(std::vector<double> v);

}  // namespace bap::report
