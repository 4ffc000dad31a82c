// The AVX2 symbol decoder: 16 rANS lanes in two registers (two independent chains), the model lookup as one gather, the
// refill as a compress-by-permutation of the next 8 words. Chosen at run time (have_avx2).
#include <immintrin.h>

#include <array>
#include <bit>
#include <cstring>

#include "codecs/bounded/impl/container.h"
#include "codecs/bounded/impl/decoder.h"
#include "codecs/bounded/impl/models.h"

namespace bap::bounded::impl {
namespace {

// For each 8-bit mask of lanes that refill, the word each lane takes (the k-th set lane the k-th).
const std::array<std::array<std::int32_t, 8>, 256>& refill_permutations() {
  static const auto table = [] {
    std::array<std::array<std::int32_t, 8>, 256> t{};
    for (int mask = 0; mask < 256; ++mask) {
      int k = 0;
      for (int l = 0; l < 8; ++l) t[mask][l] = (mask >> l) & 1 ? k++ : 0;
    }
    return t;
  }();
  return table;
}

__attribute__((target("avx2,popcnt"))) inline __m256i refill(__m256i x, const std::byte*& w) {
  const __m256i low = _mm256_set1_epi32(static_cast<int>(kRansLow - 1));
  const __m256i need = _mm256_cmpeq_epi32(_mm256_max_epu32(x, low), low);  // x ≤ 2^16 − 1
  const int mask = _mm256_movemask_ps(_mm256_castsi256_ps(need));
  if (!mask) return x;
  const __m256i words = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(w)));
  const __m256i perm = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(refill_permutations()[mask].data()));
  const __m256i placed = _mm256_permutevar8x32_epi32(words, perm);
  w += 2 * std::popcount(static_cast<unsigned>(mask));
  return _mm256_blendv_epi8(x, _mm256_or_si256(_mm256_slli_epi32(x, 16), placed), need);
}

}  // namespace

bool have_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}

__attribute__((target("avx2,popcnt"))) std::size_t decode_groups_avx2(std::uint32_t* xs, const std::byte*& w,
                                                                      const std::byte* end, std::size_t i,
                                                                      std::size_t count, std::uint32_t& c,
                                                                      std::uint32_t m, const LaneColumns& lc,
                                                                      std::uint32_t* z, Raw& raw) {
  const int* table0 = reinterpret_cast<const int*>(models()[0].table.data());
  const __m256i slot_mask = _mm256_set1_epi32(static_cast<int>(kProbScale - 1));
  const __m256i byte_mask = _mm256_set1_epi32(0xff);
  const __m256i freq_mask = _mm256_set1_epi32(0xfff);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i prob_bits = _mm256_set1_epi32(kProbBits);
  __m256i xa = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(xs));
  __m256i xb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(xs + 8));
  // Lanes 0–7 and 8–15 are independent chains; four refills of at most 8 words: 64 bytes must remain.
  for (; i + kLanes <= count && end - w >= 64; i += kLanes) {
    const std::int32_t* tab = lc.table.data() + c;
    const std::int32_t* sh = lc.shift.data() + c;
    const std::int32_t* es = lc.escape.data() + c;
    const __m256i sa = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sh));
    const __m256i sb = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sh + 8));
    // High parts: table walks.
    const __m256i ea = _mm256_i32gather_epi32(
        table0, _mm256_add_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(tab)), _mm256_and_si256(xa, slot_mask)), 4);
    const __m256i eb = _mm256_i32gather_epi32(
        table0, _mm256_add_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(tab + 8)), _mm256_and_si256(xb, slot_mask)), 4);
    __m256i ha = _mm256_and_si256(ea, byte_mask), hb = _mm256_and_si256(eb, byte_mask);
    xa = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_and_si256(_mm256_srli_epi32(ea, 8), freq_mask), _mm256_srli_epi32(xa, kProbBits)),
                          _mm256_srli_epi32(ea, 20));
    xb = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_and_si256(_mm256_srli_epi32(eb, 8), freq_mask), _mm256_srli_epi32(xb, kProbBits)),
                          _mm256_srli_epi32(eb, 20));
    xa = refill(xa, w);
    xb = refill(xb, w);
    // Low bits: uniform, the identity where there are none (shift = kProbBits).
    const __m256i la = _mm256_srlv_epi32(_mm256_and_si256(xa, slot_mask), sa);
    const __m256i lb = _mm256_srlv_epi32(_mm256_and_si256(xb, slot_mask), sb);
    xa = _mm256_add_epi32(_mm256_sllv_epi32(_mm256_srli_epi32(xa, kProbBits), sa),
                          _mm256_and_si256(xa, _mm256_sub_epi32(_mm256_sllv_epi32(one, sa), one)));
    xb = _mm256_add_epi32(_mm256_sllv_epi32(_mm256_srli_epi32(xb, kProbBits), sb),
                          _mm256_and_si256(xb, _mm256_sub_epi32(_mm256_sllv_epi32(one, sb), one)));
    xa = refill(xa, w);
    xb = refill(xb, w);
    const int escapes = _mm256_movemask_ps(_mm256_castsi256_ps(
                            _mm256_cmpeq_epi32(ha, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(es))))) |
                        _mm256_movemask_ps(_mm256_castsi256_ps(
                            _mm256_cmpeq_epi32(hb, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(es + 8))))) << 8;
    if (escapes) [[unlikely]] {
      alignas(32) std::uint32_t h[16];
      _mm256_store_si256(reinterpret_cast<__m256i*>(h), ha);
      _mm256_store_si256(reinterpret_cast<__m256i*>(h + 8), hb);
      for (int l = 0; l < 16; ++l)
        if ((escapes >> l) & 1) h[l] = raw.varint();
      ha = _mm256_load_si256(reinterpret_cast<const __m256i*>(h));
      hb = _mm256_load_si256(reinterpret_cast<const __m256i*>(h + 8));
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(z + i), _mm256_or_si256(_mm256_sllv_epi32(ha, _mm256_sub_epi32(prob_bits, sa)), la));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(z + i + 8), _mm256_or_si256(_mm256_sllv_epi32(hb, _mm256_sub_epi32(prob_bits, sb)), lb));
    c += kLanes;
    while (c >= m) c -= m;
  }
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(xs), xa);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(xs + 8), xb);
  return i;
}

}  // namespace bap::bounded::impl
