#include "codecs/bapindex/impl/reconstruct.h"

#include <cstring>

#include "codecs/bapindex/impl/bucketing.h"

namespace bap::bapindex::impl {

namespace {

// The stride as a constant where it is known (1, or the search's lanes), so the loop has no
// multiply and unrolls.
template <std::size_t Stride>
void open_rows(const SegmentRows& s, const std::uint16_t* idx, float* xhat, std::size_t stride) {
  const std::size_t m = s.m, step = Stride ? Stride : stride;
  for (std::size_t r = 0; r < s.rows; ++r) {
    const std::size_t i = s.x_row0 + r;
    float* out = xhat + i * m;
    const float* prev = out - m;
    if (s.fdf > s.exact_from) std::memcpy(out + s.exact_from, s.x + i * m + s.exact_from, (s.fdf - s.exact_from) * sizeof(float));
    const std::uint16_t* k = idx + r * m * step;
#pragma GCC unroll 4
    for (std::size_t c = s.fdf; c < m; ++c) out[c] = prev[c] + s.table[k[c * step]];
  }
}

}  // namespace

void reconstruct_open(const SegmentRows& s, const std::uint16_t* idx, float* xhat) {
  switch (s.idx_stride) {
    case 1: return open_rows<1>(s, idx, xhat, 1);
    case 8: return open_rows<8>(s, idx, xhat, 8);
    default: return open_rows<0>(s, idx, xhat, s.idx_stride);
  }
}

void reconstruct_closed(const SegmentRows& s, std::uint16_t* idx, float* xhat) {
  const std::size_t m = s.m;
  for (std::size_t r = 0; r < s.rows; ++r) {
    const std::size_t i = s.x_row0 + r;
    float* out = xhat + i * m;
    const float* prev = out - m;
    if (s.fdf > s.exact_from) std::memcpy(out + s.exact_from, s.x + i * m + s.exact_from, (s.fdf - s.exact_from) * sizeof(float));
    std::uint16_t* k = idx + r * m * s.idx_stride;
    const double* t = s.target + i * m;
    for (std::size_t c = s.fdf; c < m; ++c) {
      std::uint16_t& kc = k[c * s.idx_stride];
      kc = nearest_index(s.table, s.bits, t[c] - static_cast<double>(prev[c]));
      out[c] = prev[c] + s.table[kc];
    }
  }
}

}  // namespace bap::bapindex::impl
