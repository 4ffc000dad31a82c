#pragma once
// The decoder's arithmetic on in-memory indices: X̂ row by row, float for float as decode() does,
// so the QCP search and the closed-loop encoder see exactly what a decoder will produce.
#include <cstdint>

namespace bap::bapindex::impl {

struct SegmentRows {
  const float* table = nullptr;  // 2^b entries
  int bits = 8;
  std::size_t m = 0, fdf = 0;
  std::size_t rows = 0;          // rows of d in the segment
  std::size_t x_row0 = 0;        // X̂ row of the segment's first d row (d row r → X̂ row x_row0 + r)
  const float* x = nullptr;      // original X (n × m): the float columns are copied from it
  const double* target = nullptr;  // closed loop: xu (n × m), the values to approach
  std::size_t idx_stride = 1;    // the index of (r, c) is idx[(r·m + c)·idx_stride] (SegmentLists::build_lanes)
  // Float columns [0, exact_from) of X̂ already hold X (an earlier call's, for a smaller FDF):
  // only [exact_from, fdf) are copied.
  std::size_t exact_from = 0;
};

// Open loop: X̂[i][c] = X̂[i−1][c] + table[idx] for c ≥ FDF, X̂[i][c] = X[i][c] for c < FDF.
void reconstruct_open(const SegmentRows& s, const std::uint16_t* idx, float* xhat);
// Closed loop: idx[pos] = the entry nearest to target[i][c] − X̂[i−1][c], then the same update.
void reconstruct_closed(const SegmentRows& s, std::uint16_t* idx, float* xhat);

}  // namespace bap::bapindex::impl
