// The AVX-512 block decoder: 16 columns a register. One 64-byte load holds a
// group's bytes of a row; a VBMI byte permute (vpermb) puts each value's four
// bytes in its lane, a variable shift (vpsrlvd), a mask and the bias finish the
// unpack. The block's layout (widths → bit offsets → permutes) is computed in
// registers too: a prefix sum of 16 widths is four lane shifts. Chosen at run
// time.
#include "codecs/common/intrinsics.h" // first: its pragmas cover this file

#include "codecs/bounded_pack/impl/kernels.h"

namespace bap::bounded_pack::impl {
namespace {

#define BAP_AVX512                                                             \
  __attribute__((target("avx512f,avx512bw,avx512vl,avx512vbmi")))

struct Unpack {
  const std::byte *window; // in the first row; later rows add row_bytes
  __m512i perm, shift, mask, bias;
};

BAP_AVX512 inline __m512i fields(const std::byte *at, const Unpack &u) {
  const __m512i bytes = _mm512_loadu_si512(at);
  return _mm512_and_si512(
      _mm512_srlv_epi32(_mm512_permutexvar_epi8(u.perm, bytes), u.shift),
      u.mask);
}

BAP_AVX512 inline __m512i lanes_up(__m512i v,
                                   int k) { // lane i gets v[i − k], zeros below
  switch (k) {
  case 1:
    return _mm512_alignr_epi32(v, _mm512_setzero_si512(), 15);
  case 2:
    return _mm512_alignr_epi32(v, _mm512_setzero_si512(), 14);
  case 4:
    return _mm512_alignr_epi32(v, _mm512_setzero_si512(), 12);
  default:
    return _mm512_alignr_epi32(v, _mm512_setzero_si512(), 8);
  }
}

// The unpack of group g of a row laid out by `u` (a RowUnpack of 16 lanes).
BAP_AVX512 inline Unpack row_group(const std::byte *row, const RowUnpack &u,
                                   std::uint32_t g) {
  return {row + u.window[g], _mm512_loadu_si512(u.bytes + 16 * g),
          _mm512_loadu_si512(u.shift + 16 * g),
          _mm512_loadu_si512(u.mask + 16 * g), _mm512_setzero_si512()};
}

// Group g's residual unpack from the block's width row; `carry` is the bits of
// the groups before it, in every lane (kept in a vector, the chain from group to
// group is one permute and one add; the scalar window is read off it aside).
BAP_AVX512 inline Unpack residual_group(const StreamPlan &p,
                                        const std::byte *width_row,
                                        const std::byte *rows, std::uint32_t g,
                                        __m512i &carry) {
  // Past column m the width row's masks and the floors are 0, so the widths
  // there are 0 with no lane mask.
  const Unpack wu = row_group(width_row, p.widths, g);
  const __m512i f = fields(wu.window, wu),
                up = _mm512_loadu_si512(p.bias_bit + 16 * g);
  const __m512i width = _mm512_add_epi32(_mm512_srlv_epi32(f, up),
                                         _mm512_loadu_si512(p.floor + 16 * g));
  __m512i sum = _mm512_add_epi32(width, lanes_up(width, 1));
  sum = _mm512_add_epi32(sum, lanes_up(sum, 2));
  sum = _mm512_add_epi32(sum, lanes_up(sum, 4));
  sum = _mm512_add_epi32(sum, lanes_up(sum, 8));
  const __m512i bit = _mm512_add_epi32(_mm512_sub_epi32(sum, width), carry);
  const __m512i wv = _mm512_srli_epi32(carry, 3);
  const auto window =
      static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm512_castsi512_si128(wv)));
  carry = _mm512_add_epi32(
      carry, _mm512_permutexvar_epi32(_mm512_set1_epi32(15), sum));
  const __m512i at = _mm512_sub_epi32(_mm512_srli_epi32(bit, 3), wv);
  const __m512i spread = _mm512_shuffle_epi8(
      at, _mm512_set4_epi32(0x0c0c0c0c, 0x08080808, 0x04040404, 0x00000000));
  const __m512i one = _mm512_set1_epi32(1);
  const __m512i top = _mm512_sllv_epi32(one, width);
  return {rows + window,
          _mm512_add_epi32(spread, _mm512_set1_epi32(0x03020100)),
          _mm512_and_si512(bit, _mm512_set1_epi32(7)),
          _mm512_sub_epi32(top, one),
          _mm512_sub_epi32(_mm512_srli_epi32(top, 1), _mm512_and_si512(f, up))};
}

// G groups in registers (G = 64: any width, the state spills to the stack).
template <std::uint32_t G>
BAP_AVX512 void run_block(const StreamPlan &p, const std::byte *block,
                          std::uint32_t last, std::uint32_t from, float *out) {
  const std::uint32_t m = p.m, groups = G < kMaxDofs / 16 ? G : p.padded / 16;
  const __mmask16 tail =
      static_cast<__mmask16>(m % 16 ? (1u << (m % 16)) - 1 : 0xffff);
  const std::byte *first = block + p.width_row_bytes;
  const std::byte *rows = first + p.base_row_bytes;
  // k1: the column's last k; d: its last step k1 − k2 (0 on the block's first
  // frame), so the prediction k1 + o2·d and the next step cost two adds, one
  // of them under the order-2 mask (a mask register, not a vector: four groups'
  // state then fits the 32 vector registers without spills).
  __m512i k1[G], d[G];
  __mmask16 o2[G];
  __m512 step[G];
  Unpack u[G];
  __m512i carry = _mm512_setzero_si512();
#pragma GCC unroll 4
  for (std::uint32_t g = 0; g < groups; ++g) {
    const Unpack base = row_group(first, p.base, g);
    k1[g] = _mm512_add_epi32(fields(base.window, base),
                             _mm512_loadu_si512(p.kmin + 16 * g));
    d[g] = _mm512_setzero_si512();
    const __m512i order2 = _mm512_loadu_si512(p.order2 + 16 * g);
    o2[g] = _mm512_test_epi32_mask(order2, order2);
    step[g] = _mm512_loadu_ps(p.step.data() + 16 * g);
    if (from == 0)
      _mm512_mask_storeu_ps(out + 16 * g, g + 1 < groups ? 0xffff : tail,
                            _mm512_mul_ps(_mm512_cvtepi32_ps(k1[g]), step[g]));
    u[g] = residual_group(p, block, rows, g, carry);
  }
  const std::size_t row_bytes =
      (static_cast<std::uint32_t>(
           _mm_cvtsi128_si32(_mm512_castsi512_si128(carry))) +
       7) /
      8;
  for (std::uint32_t i = 1; i <= last; ++i) {
    const std::size_t skip = (i - 1) * row_bytes;
#pragma GCC unroll 4
    for (std::uint32_t g = 0; g < groups; ++g) {
      const __m512i r =
          _mm512_sub_epi32(fields(u[g].window + skip, u[g]), u[g].bias);
      d[g] = _mm512_mask_add_epi32(r, o2[g], r, d[g]);
      k1[g] = _mm512_add_epi32(k1[g], d[g]);
    }
    if (i >= from) {
      float *o = out + std::size_t{i - from} * m;
#pragma GCC unroll 4
      for (std::uint32_t g = 0; g < groups; ++g)
        _mm512_mask_storeu_ps(
            o + 16 * g, g + 1 < groups ? 0xffff : tail,
            _mm512_mul_ps(_mm512_cvtepi32_ps(k1[g]), step[g]));
    }
  }
}

} // namespace

bool have_avx512_vbmi() {
  static const bool yes = __builtin_cpu_supports("avx512f") &&
                          __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl") &&
                          __builtin_cpu_supports("avx512vbmi");
  return yes;
}

BAP_AVX512 void decode_block_avx512(const StreamPlan &p, const std::byte *block,
                                    std::uint32_t last, std::uint32_t from,
                                    float *out, BlockState &) {
  switch (p.padded / 16) {
  case 1:
    return run_block<1>(p, block, last, from, out);
  case 2:
    return run_block<2>(p, block, last, from, out);
  case 3:
    return run_block<3>(p, block, last, from, out);
  case 4:
    return run_block<4>(p, block, last, from, out);
  default:
    return run_block<kMaxDofs / 16>(p, block, last, from, out);
  }
}

} // namespace bap::bounded_pack::impl
