#pragma once
// Rate-distortion narrowing, encoder only: the verified steps leave most
// frames well inside the bound (the step scale is set by the worst frame), so
// per block a column's residuals are re-quantised, in closed loop, into a range
// one bit narrower, and kept where the block's frames still meet the bound by
// FK. The stream format is unchanged; the guarantee is the measured FK error,
// as before.
#include <cstdint>
#include <vector>

#include "codecs/motion/motion.h"

namespace bap::bounded_pack::impl {

struct NarrowReport {
  std::uint64_t tried = 0, kept = 0; // one-bit narrowings of a block column
  double measured_max_units = 0;     // the max joint error after narrowing
};

// k (n × m, row-major) holds round(X / step); step are the float-rounded steps
// (value = float(k) · float(step)); order2 the predictor each column will use.
// Narrows k in place; every frame's max joint error stays ≤ target_units
// (skeleton length units), and every |k| < max_abs_k.
void narrow_blocks(const Motion &m, const std::vector<double> &step,
                   const std::vector<bool> &order2, std::uint32_t block,
                   double target_units, double max_abs_k,
                   std::vector<std::int32_t> &k, NarrowReport &report);

} // namespace bap::bounded_pack::impl
