// The reference decoder loop: per value an index load, a table lookup and one float add.
#include <cstring>

#include "codecs/bapindex/impl/decode_kernels.h"

namespace bap::bapindex::impl {

namespace {

inline float load_f32(const std::byte* p) {
  float v;
  std::memcpy(&v, p, 4);
  return v;
}
inline std::uint32_t load_u32(const std::byte* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
inline std::uint16_t load_u16(const std::byte* p) {
  std::uint16_t v;
  std::memcpy(&v, p, 2);
  return v;
}

template <Layout L>
inline std::uint32_t index_at(const std::byte* base, std::size_t j, int bits, std::uint32_t mask) {
  if constexpr (L == Layout::u8) {
    (void)bits, (void)mask;
    return static_cast<std::uint32_t>(base[j]);
  } else if constexpr (L == Layout::u16) {
    (void)bits, (void)mask;
    return load_u16(base + 2 * j);
  } else {
    // LSB-first bit stream: shift and mask. At least 3 bytes (the trailer) follow any index byte,
    // so the 4-byte load stays inside the file.
    const std::size_t bit = j * static_cast<std::size_t>(bits);
    return (load_u32(base + (bit >> 3)) >> (bit & 7)) & mask;
  }
}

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
      x[fdf + c] = p[fdf + c] + load_f32(a.table + 4 * (k & mask));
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
