#pragma once
// Change points in a series of measurements taken commit after commit: the E-divisive means method of
// Matteson & James (2014), as MongoDB's signal processing and Apache Otava (Hunter) use it. The
// divergence of two samples is the energy distance with exponent alpha; the best split of a segment
// maximises q̂ = nm/(n+m) · ê; a split is kept when a permutation test finds it significant, then each
// side is searched again (hierarchically), until no split is significant.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace bap::report {

struct ChangePointOptions {
  double alpha = 1.0;              // |x − y|^alpha, 0 < alpha < 2 (1: MongoDB's and Otava's choice)
  std::size_t permutations = 199;  // per candidate; the smallest p it can give is 1/(permutations + 1)
  double max_p = 0.05;             // a split is significant when p ≤ max_p
  std::uint64_t seed = 0x5eed;     // the permutations are pseudo-random but fixed: one page, one answer
  // A group (a commit) with more samples is thinned to this many at evenly spaced quantiles (its
  // shape kept; the quantiles (k + ½)/m, so not its extremes), so the cost stays O((groups · cap)²) per permutation; 0 keeps every sample.
  std::size_t max_samples_per_group = 16;
  // And to max_samples_total / groups (at least one each): a long history costs no more than a short one.
  std::size_t max_samples_total = 160;
  // A significant change whose medians either side differ by less than this fraction is reported
  // apart (below_floor), not as a change: on a shared VM runs of one binary differ by a few percent.
  double min_magnitude = 0.05;
  // Search on log values (every value must be positive): a cost's step is a ratio, and one slow
  // repetition 10× the median (a busy VM's preemption) then weighs as a factor, not as its nanoseconds.
  bool log_scale = false;
};

struct ChangePoint {
  std::size_t group = 0;   // the first group after the change
  double q = 0;            // q̂ at the split, on the segment it split
  double p_value = 1;      // permutation test
  // Medians of the samples of the final segments either side (as Otava reports a change against its
  // neighbours), and their ratio after / before.
  double median_before = 0, median_after = 0, ratio = 1;
  bool below_floor = false;  // |ratio − 1| < min_magnitude: significant but too small to call
};

// ê(X, Y; alpha) = 2/(nm) Σ|x−y|^α − C(n,2)⁻¹ Σ_{i<k}|x_i−x_k|^α − C(m,2)⁻¹ Σ_{j<k}|y_j−y_k|^α (a
// within term is 0 for a sample of one), and q̂ = nm/(n+m) · ê. Both samples non-empty.
double energy_divergence(std::span<const double> x, std::span<const double> y, double alpha = 1.0);
double e_divisive_statistic(std::span<const double> x, std::span<const double> y, double alpha = 1.0);

// The change points of `groups` (each a commit's samples, in commit order; empty groups are not
// allowed), in group order. A change falls only between groups. Throws std::invalid_argument for an
// empty group, a non-finite value, a value ≤ 0 with log_scale, or alpha outside (0, 2).
std::vector<ChangePoint> e_divisive(const std::vector<std::vector<double>>& groups, const ChangePointOptions& options = {});

}  // namespace bap::report
