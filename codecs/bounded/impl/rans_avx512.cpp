// The AVX-512 symbol decoder: all 16 rANS lanes in one register, the model lookup as one gather, the
// refill as one expand (vpexpandd places the next words into the lanes that need them, in lane order,
// which is the order the scalar loop and the AVX2 path take them). Chosen at run time (have_avx512).
#include "codecs/common/intrinsics.h"  // first: its pragmas cover this file

#include <bit>
#include <cstring>

#include "codecs/bounded/impl/container.h"
#include "codecs/bounded/impl/decoder.h"
#include "codecs/bounded/impl/models.h"

namespace bap::bounded::impl {
namespace {

#define BAP_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl,popcnt")))

BAP_AVX512 inline __m512i refill(__m512i x, const std::byte*& w) {
  const __mmask16 need = _mm512_cmplt_epu32_mask(x, _mm512_set1_epi32(static_cast<int>(kRansLow)));
  if (!need) return x;
  const __m512i words = _mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(w)));
  w += 2 * std::popcount(static_cast<unsigned>(need));
  return _mm512_mask_or_epi32(x, need, _mm512_slli_epi32(x, 16), _mm512_maskz_expand_epi32(need, words));
}

}  // namespace

bool have_avx512() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl");
  return yes;
}

BAP_AVX512 std::size_t decode_groups_avx512(std::uint32_t* xs, const std::byte*& w, const std::byte* end, std::size_t i,
                                            std::size_t count, std::uint32_t& c, std::uint32_t m,
                                            const LaneColumns& lc, std::uint32_t* z, Raw& raw) {
  static_assert(kLanes == 16, "one zmm register of 32-bit states");
  const int* table0 = reinterpret_cast<const int*>(models()[0].table.data());
  const __m512i slot_mask = _mm512_set1_epi32(static_cast<int>(kProbScale - 1));
  const __m512i byte_mask = _mm512_set1_epi32(0xff);
  const __m512i freq_mask = _mm512_set1_epi32(0xfff);
  const __m512i one = _mm512_set1_epi32(1);
  const __m512i prob_bits = _mm512_set1_epi32(kProbBits);
  __m512i x = _mm512_loadu_si512(xs);
  // Two refills of at most 16 words each: 64 bytes must remain.
  for (; i + kLanes <= count && end - w >= 64; i += kLanes) {
    const __m512i tab = _mm512_loadu_si512(lc.table.data() + c);
    const __m512i sh = _mm512_loadu_si512(lc.shift.data() + c);
    const __m512i es = _mm512_loadu_si512(lc.escape.data() + c);
    // High parts: table walks.
    const __m512i e = _mm512_i32gather_epi32(_mm512_add_epi32(tab, _mm512_and_si512(x, slot_mask)), table0, 4);
    __m512i h = _mm512_and_si512(e, byte_mask);
    x = _mm512_add_epi32(_mm512_mullo_epi32(_mm512_and_si512(_mm512_srli_epi32(e, 8), freq_mask), _mm512_srli_epi32(x, kProbBits)),
                         _mm512_srli_epi32(e, 20));
    x = refill(x, w);
    // Low bits: uniform, the identity where there are none (shift = kProbBits).
    const __m512i lo = _mm512_srlv_epi32(_mm512_and_si512(x, slot_mask), sh);
    x = _mm512_add_epi32(_mm512_sllv_epi32(_mm512_srli_epi32(x, kProbBits), sh),
                         _mm512_and_si512(x, _mm512_sub_epi32(_mm512_sllv_epi32(one, sh), one)));
    x = refill(x, w);
    const __mmask16 escapes = _mm512_cmpeq_epi32_mask(h, es);
    if (escapes) [[unlikely]] {
      alignas(64) std::uint32_t hs[16];
      _mm512_store_si512(hs, h);
      for (int l = 0; l < 16; ++l)
        if ((escapes >> l) & 1) hs[l] = raw.varint();
      h = _mm512_load_si512(hs);
    }
    _mm512_storeu_si512(z + i, _mm512_or_si512(_mm512_sllv_epi32(h, _mm512_sub_epi32(prob_bits, sh)), lo));
    c += kLanes;
    while (c >= m) c -= m;
  }
  _mm512_storeu_si512(xs, x);
  return i;
}

}  // namespace bap::bounded::impl
