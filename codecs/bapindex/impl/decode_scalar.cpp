// The reference decoder loop: per value an index load, a table lookup and one float add.
#include <cstring>

#include "codecs/bapindex/impl/decode_kernels.h"
#include "base/bytes.h"

namespace bap::bapindex::impl {

namespace {

template <Layout L>
std::uint32_t segment(const SegmentArgs& a) {
  const std::uint32_t mask = (1u << a.bits) - 1;
  const std::size_t m = a.m, fdf = a.fdf, w = m - fdf;
  std::uint32_t acc = 0;
  for (std::size_t r = 0; r < a.rows; ++r) {
    float* x = a.out + r * m;
    std::memcpy(x, a.floats + r * fdf * 4, fdf * 4);
    const float* p = r == 0 ? a.prev : x - m;
    for (std::size_t c = 0; c < w; ++c) {
      const std::uint32_t k = index_at<L>(a.indices, r * w + c, a.bits, mask);
      acc |= k;
      x[fdf + c] = p[fdf + c] + load_le<float>(a.table + 4 * (k & mask));
    }
  }
  return acc;
}

}  // namespace

std::uint32_t decode_segment_scalar(const SegmentArgs& a) {
  switch (a.layout) {
    case Layout::u8: return segment<Layout::u8>(a);
    case Layout::u16: return segment<Layout::u16>(a);
    case Layout::packed: break;
  }
  return segment<Layout::packed>(a);
}

}  // namespace bap::bapindex::impl
