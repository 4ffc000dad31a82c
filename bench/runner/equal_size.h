#pragma once
// Table 2's error-bounded rows (bounded-rans, bounded-pack) are at the equal-size budget: the
// --max-error bound whose file is the largest that fits MPEG-4's file bytes, found by bisection over
// the bound.
#include <cstddef>
#include <string>

#include "codecs/motion/motion.h"

namespace bap::bench {

struct EqualSizeBound {
  bool feasible = false;    // some bound in the codec's --max-error range gives a file ≤ the budget
  double bound_cm = 0;      // the chosen --max-error (4 significant digits); the loosest tried when infeasible
  std::string option;       // its text as passed to the codec ("0.2718")
  std::size_t bytes = 0;    // that file's bytes
  double tighter_cm = 0;    // the bisection's other end: a tighter bound whose file does not fit (0: none, the
  std::size_t tighter_bytes = 0;  //   smallest bound fits), ≥ bound_cm / 1.001 or its 4-digit neighbour
  int encodes = 0;          // encodes the search took
};

// For `codec`, a registry codec with a number option `max-error` in cm (its declared range bounds the
// search). Bracket the budget from `start_cm` by halving or doubling the bound, then bisect in
// log(bound) on 4-significant-digit bounds until the ends are within 0.1 % (or neighbours): the chosen
// bound fits and the tighter end, just below it, does not, so its file is the largest that fits there.
// File bytes are not monotone in the bound at the 1 % scale (the verified step scale lands on other
// steps), so a bound far tighter may fit again; the search reports this crossing, not a global optimum.
EqualSizeBound equal_size_bound(const std::string& codec, const Motion& m, std::size_t budget_bytes, double start_cm);

}  // namespace bap::bench
