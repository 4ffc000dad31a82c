#pragma once
// Table 2's error-bounded rows: the codec's bound (a number option in cm, e.g. --max-error) bisected
// so that its file is the largest that fits the budget row's bytes.
#include <cstddef>
#include <string>

#include "codecs/study/study.h"

namespace bap {

struct EqualSizeBound {
  bool feasible = false;    // some bound in the option's range gives a file ≤ the budget
  double bound_cm = 0;      // the chosen bound (4 significant digits); the loosest tried when infeasible
  std::string option;       // its text as passed to the codec ("0.2718")
  std::size_t bytes = 0;    // that file's bytes
  double tighter_cm = 0;    // the bisection's other end: a tighter bound whose file does not fit (0: none, the
  std::size_t tighter_bytes = 0;  //   smallest bound fits), ≥ bound_cm / 1.001 or its 4-digit neighbour
  int encodes = 0;          // encodes the search took
};

// `bound` is a number option with a finite range above 0 (its range bounds the search). Bracket the
// budget from `start_cm` by halving or doubling the bound, then bisect in log(bound) on
// 4-significant-digit bounds until the ends are within 0.1 % (or neighbours): the chosen bound fits and
// the tighter end, just below it, does not, so its file is the largest that fits there. File bytes are
// not monotone in the bound at the 1 % scale (a verified step scale lands on other steps), so a bound
// far tighter may fit again; this is the crossing, not a global optimum. `file_bytes(options)` encodes.
EqualSizeBound equal_size_bound(const OptionSpec& bound, const std::function<std::size_t(const CodecOptions&)>& file_bytes,
                                std::size_t budget_bytes, double start_cm);

// A Table 2 row at the equal-size bound, from the budget row's max error: its settings are
// <label>_<bound>_bound_cm, _tighter_bound_cm, _tighter_bound_bytes and _bisection_encode_calls.
StudyRow equal_size_row(std::string label, std::string title, const OptionSpec& bound);

}  // namespace bap
