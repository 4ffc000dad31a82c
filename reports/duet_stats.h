#pragma once
// The statistics of `bapbench duet`: per round, one batch of A and one of B were timed back to back (in a
// random order), so each round gives one paired log ratio log(B/A) in which whatever the machine did in
// that moment cancels. Over the rounds: a Student-t interval on the mean log ratio, a change-point test
// on the series (a ratio that moved during the run is not one ratio), and the verdict against a noise floor.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "reports/compare_stats.h"

namespace bap::report {

// The t interval, not a bootstrap: the rounds are few (10–40), where percentile bootstraps are known to
// undercover; the log ratios of batch medians are near-symmetric, so the t interval's normality
// assumption is a mild one; and it is deterministic, so a duet.csv can be checked by hand.
struct PairedInterval {
  std::size_t rounds = 0;
  double mean_log = 0, sd_log = 0;
  double half_width = 0;              // t(rounds − 1) · sd / √rounds on the log scale
  double ratio = 1;                   // exp(mean_log): the geometric mean of B/A over the rounds
  std::optional<double> ci_low, ci_high;  // empty with fewer than 2 rounds
  std::optional<double> p_value;      // paired t test against ratio 1, two-sided
};
PairedInterval paired_interval(std::span<const double> log_ratios, double confidence = 0.95);

// At most one step in the mean of a series in time order (CUSUM: max over k of |Σ_{i≤k}(x_i − x̄)|), and
// the permutation p-value of that maximum (reshuffled series, a fixed seed: the same series gives the same
// answer). Series shorter than 8 are not tested (found = false, tested = false).
struct ChangePoint {
  bool tested = false;
  bool found = false;         // p < alpha and |after − before| ≥ min_step
  std::size_t at = 0;         // the first round of the second segment (0-based)
  double before = 0, after = 0;  // the segments' mean log ratios
  double p_value = 1;
};
ChangePoint change_point(std::span<const double> series, double min_step, double alpha = 0.01, int permutations = 999,
                         std::uint64_t seed = 20261225);

// faster/slower when the whole interval lies beyond the floor (log1p of it on the log scale, as compare's
// verdict_beyond), same otherwise; unknown with fewer than 3 rounds or where a change point was found.
struct DuetVerdict {
  Verdict verdict = Verdict::unknown;
  std::string note;
};
DuetVerdict duet_verdict(const PairedInterval& p, const ChangePoint& cp, double floor_log);

// What an A/A series says two processes of one binary differ by: the farther end of its interval from 1,
// on the log scale, or `minimum` (the stated floor) where that is more. A B/A claim must clear it.
double noise_floor_of(const PairedInterval& aa, double minimum);

// Two-sided p-value of Student's t with `df` degrees of freedom: P(|T| ≥ |t|).
double student_t_two_sided_p(double t, int df);

}  // namespace bap::report
