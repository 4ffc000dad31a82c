#pragma once
// Table 2's bounded-rans row is at the equal-size budget: the --max-error bound whose file is the
// largest that fits MPEG-4's file bytes, found by bisection over the bound.
#include <cstddef>
#include <string>

#include "codecs/motion/motion.h"

namespace bap::bench {

struct EqualSizeBound {
  bool feasible = false;    // some bound in [kMinBoundCm, kMaxBoundCm] gives a file ≤ the budget
  double bound_cm = 0;      // the chosen --max-error (4 significant digits); the largest tried when infeasible
  std::string option;       // its text as passed to the codec ("0.2718")
  std::size_t bytes = 0;    // that file's bytes
  int encodes = 0;          // encodes the search took
};

inline constexpr double kMinBoundCm = 1e-4, kMaxBoundCm = 1000;  // bounded-rans' --max-error range

// File bytes fall as the bound grows, so: bracket the budget from `start_cm` by doubling or halving,
// then bisect in log(bound) on 4-significant-digit bounds until neighbours meet (or within 0.1 %).
// Of every bound tried whose file fits, the one with the most bytes (then the smaller bound) is chosen,
// so a non-monotone step never picks a file above the budget.
EqualSizeBound equal_size_bound(const Motion& m, std::size_t budget_bytes, double start_cm);

}  // namespace bap::bench
