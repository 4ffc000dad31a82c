// The AVX2 block decoder: 8 columns a register, as two 4-column halves. Each
// half loads the 16 bytes from its first value; a byte shuffle (vpshufb) puts
// each value's four bytes in its lane, a variable shift (vpsrlvd), a mask and
// the bias finish the unpack. Chosen at run time (have_avx2).
#include "codecs/common/intrinsics.h" // first: its pragmas cover this file

#include "codecs/bounded_pack/impl/kernels.h"

namespace bap::bounded_pack::impl {
namespace {

#define BAP_AVX2 __attribute__((target("avx2")))

// Lanes 8g..8g+7 of a padded per-column vector.
BAP_AVX2 inline __m256i octet(const std::uint32_t *v, std::uint32_t g) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i *>(v + 8 * g));
}
BAP_AVX2 inline __m256i octet(const std::vector<std::uint32_t> &v,
                              std::uint32_t g) {
  return octet(v.data(), g);
}

// Columns 8g..8g+7 of the row at `row`, by the quads' windows and lanes of `u`.
BAP_AVX2 inline __m256i fields(const std::byte *row, const RowUnpack &u,
                               std::uint32_t g) {
  const auto *lo = reinterpret_cast<const __m128i *>(row + u.window[2 * g]);
  const auto *hi = reinterpret_cast<const __m128i *>(row + u.window[2 * g + 1]);
  const __m256i picked =
      _mm256_shuffle_epi8(_mm256_loadu2_m128i(hi, lo), octet(u.bytes, g));
  return _mm256_and_si256(_mm256_srlv_epi32(picked, octet(u.shift, g)),
                          octet(u.mask, g));
}

BAP_AVX2 inline void store_values(__m256i k, const float *step, float *out,
                                  std::uint32_t lanes) {
  const __m256 v = _mm256_mul_ps(_mm256_cvtepi32_ps(k), _mm256_loadu_ps(step));
  if (lanes >= 8) {
    _mm256_storeu_ps(out, v);
  } else {
    const __m256i keep =
        _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(lanes)),
                           _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    _mm256_maskstore_ps(out, keep, v);
  }
}

} // namespace

BAP_AVX2 void decode_block_avx2(const StreamPlan &p, const std::byte *block,
                                std::uint32_t last, std::uint32_t from,
                                float *out, BlockState &st) {
  const std::uint32_t m = p.m, octets = (m + 7) / 8;
  const std::uint32_t row_bytes = residual_layout(p, block, st);
  st.rows4.build(st.bit.data(), st.width.data(), m, p.padded, 4);
  const std::byte *row = block + p.width_row_bytes;
  // k1: the last k; d: the last step k1 − k2 (0 on the block's first frame).
  __m256i k1[kMaxDofs / 8], d[kMaxDofs / 8];
  for (std::uint32_t g = 0; g < octets; ++g) {
    k1[g] = _mm256_add_epi32(fields(row, p.base, g), octet(p.kmin, g));
    d[g] = _mm256_setzero_si256();
    if (from == 0)
      store_values(k1[g], p.step.data() + 8 * g, out + 8 * g, m - 8 * g);
  }
  row += p.base_row_bytes;
  for (std::uint32_t i = 1; i <= last; ++i, row += row_bytes) {
    for (std::uint32_t g = 0; g < octets; ++g) {
      const __m256i r = _mm256_sub_epi32(fields(row, st.rows4, g), octet(st.bias, g));
      d[g] = _mm256_add_epi32(r, _mm256_and_si256(octet(p.order2, g), d[g]));
      k1[g] = _mm256_add_epi32(k1[g], d[g]);
      if (i >= from)
        store_values(k1[g], p.step.data() + 8 * g,
                     out + std::size_t{i - from} * m + 8 * g, m - 8 * g);
    }
  }
}

} // namespace bap::bounded_pack::impl
