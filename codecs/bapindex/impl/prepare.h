#pragma once
// What both the encoder and the QCP search derive from X before bucketing: d (eq. 2's row
// differences, optionally unwrapped), its integer keys after scaling by RQT, and the per-column
// level constants of the table modes.
#include <cstdint>
#include <vector>

#include "codecs/bapindex/bapindex.h"

namespace bap::bapindex::impl {

struct Prepared {
  std::size_t n = 0, m = 0;
  std::vector<double> xu;          // n × m: X, unwrapped when asked (closed-loop targets)
  std::vector<double> d;           // (n − 1) × m: xu[i+1] − xu[i]
  std::vector<std::int64_t> key;   // (n − 1) × m: round(d · M)
  std::vector<int> level;          // per column, ≥ 1
  std::vector<double> weight;      // per column: 1/level^α (eq. 1)
};

// Checks the motion (finite values, column levels) and the QCP; throws InputError / UsageError.
Prepared prepare(const Motion& mo, const Params& p);

}  // namespace bap::bapindex::impl
