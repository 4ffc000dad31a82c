// AVX2 decoder loop: 8 columns at a time, the table entries fetched by vpgatherdd (vgatherdps);
// packed indices are gathered as 32-bit words at their byte offsets and shifted into place.
// Compiled for AVX2 per function, so the build needs no -march; run only when cpuid says so.
#include "codecs/common/intrinsics.h"  // first: its pragmas cover this file

#include <algorithm>
#include <cstring>

#include "codecs/bapindex/impl/decode_kernels.h"

namespace bap::bapindex::impl {

namespace {

#define BAP_AVX2 __attribute__((target("avx2")))

// The raw (unmasked) indices of columns [c, c + n) of row r, n ≤ 8; unused lanes are 0.
template <Layout L>
BAP_AVX2 inline __m256i load_indices(const SegmentArgs& a, std::size_t j0, std::size_t n, __m256i lane_bits) {
  if (n == 8) {
    if constexpr (L == Layout::u8) {
      return _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(a.indices + j0)));
    } else if constexpr (L == Layout::u16) {
      return _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a.indices + 2 * j0)));
    } else {
      // bit s = (j0 + lane)·b: the 32-bit word at byte s/8 holds the index at bit s%8 (b ≤ 16 and
      // at least 3 bytes follow any index byte, as in the scalar loop).
      const __m256i s = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(j0 * static_cast<std::size_t>(a.bits))),
                                         lane_bits);
      const __m256i words = _mm256_i32gather_epi32(reinterpret_cast<const int*>(a.indices), _mm256_srli_epi32(s, 3), 1);
      return _mm256_srlv_epi32(words, _mm256_and_si256(s, _mm256_set1_epi32(7)));
    }
  }
  alignas(32) std::uint32_t k[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t j = j0 + c;
    if constexpr (L == Layout::u8) {
      k[c] = static_cast<std::uint32_t>(a.indices[j]);
    } else if constexpr (L == Layout::u16) {
      std::uint16_t v;
      std::memcpy(&v, a.indices + 2 * j, 2);
      k[c] = v;
    } else {
      const std::size_t bit = j * static_cast<std::size_t>(a.bits);
      std::uint32_t v;
      std::memcpy(&v, a.indices + (bit >> 3), 4);
      k[c] = v >> (bit & 7);
    }
  }
  return _mm256_load_si256(reinterpret_cast<const __m256i*>(k));
}

template <Layout L>
BAP_AVX2 std::uint32_t segment(const SegmentArgs& a) {
  const std::size_t m = a.m, fdf = a.fdf, w = m - fdf;
  const __m256i mask = _mm256_set1_epi32((1 << a.bits) - 1);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i lane_bits = _mm256_mullo_epi32(lane, _mm256_set1_epi32(a.bits));
  const float* table = reinterpret_cast<const float*>(a.table);
  __m256i acc = _mm256_setzero_si256();
  for (std::size_t r = 0; r < a.rows; ++r) {
    float* x = a.out + r * m;
    std::memcpy(x, a.floats + r * fdf * 4, fdf * 4);
    const float* p = r == 0 ? a.prev : x - m;
    for (std::size_t c = 0; c < w; c += 8) {
      const std::size_t n = std::min<std::size_t>(8, w - c);
      const __m256i raw = load_indices<L>(a, r * w + c, n, lane_bits);
      if constexpr (L != Layout::packed) acc = _mm256_or_si256(acc, raw);
      const __m256i k = _mm256_and_si256(raw, mask);
      if (n == 8) {
        const __m256 t = _mm256_i32gather_ps(table, k, 4);
        _mm256_storeu_ps(x + fdf + c, _mm256_add_ps(_mm256_loadu_ps(p + fdf + c), t));
      } else {
        const __m256i live = _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(n)), lane);
        const __m256 t = _mm256_mask_i32gather_ps(_mm256_setzero_ps(), table, k, _mm256_castsi256_ps(live), 4);
        _mm256_maskstore_ps(x + fdf + c, live, _mm256_add_ps(_mm256_maskload_ps(p + fdf + c, live), t));
      }
    }
  }
  alignas(32) std::uint32_t lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), acc);
  std::uint32_t all = 0;
  for (std::uint32_t v : lanes) all |= v;
  return all;
}

}  // namespace

std::uint32_t decode_segment_avx2(const SegmentArgs& a) {
  switch (a.layout) {
    case Layout::u8: return segment<Layout::u8>(a);
    case Layout::u16: return segment<Layout::u16>(a);
    case Layout::packed: break;
  }
  return segment<Layout::packed>(a);
}

}  // namespace bap::bapindex::impl
