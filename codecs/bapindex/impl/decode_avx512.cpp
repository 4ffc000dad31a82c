// AVX-512 VBMI decoder loop for b ≤ 8: a row's 64 indices sit in one zmm of bytes, and the table
// is held as four byte planes (byte p of every entry), so each plane is one byte permute:
// vpermb for b ≤ 6, vpermi2b for b = 7, two vpermi2b and a blend on bit 7 for b = 8. Two rounds
// of unpacks put the four planes back together as 4 × 16 floats, which are added to the running
// sum held in registers. Packed indices are unpacked by vpermb (gather each qword's bytes) and
// vpmultishiftqb (shift each index to its byte). b > 8 goes to the AVX2 loop.
// GCC 12's AVX-512 intrinsics start from _mm512_undefined_*(), which -Wuninitialized flags
// (GCC bug 105593); the values are fully overwritten.
#pragma GCC diagnostic ignored "-Wuninitialized"
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC only; clang has no such group
#endif
#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "codecs/bapindex/impl/decode_kernels.h"

namespace bap::bapindex::impl {

namespace {

#define BAP_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl,avx512vbmi")))

// The unpacks leave float k, lane L, element e holding the index at byte 16L + 4k + e; this
// permute puts column 16k + 4L + e there, so the four vectors come out in column order.
constexpr std::array<std::uint8_t, 64> column_order() {
  std::array<std::uint8_t, 64> c{};
  for (int pos = 0; pos < 64; ++pos) {
    const int L = pos / 16, k = (pos % 16) / 4, e = pos % 4;
    c[static_cast<std::size_t>(pos)] = static_cast<std::uint8_t>(16 * k + 4 * L + e);
  }
  return c;
}
alignas(64) constexpr std::array<std::uint8_t, 64> kColumnOrder = column_order();

// Byte permute and shift controls that unpack 64 b-bit indices starting at bit `off` (0..7) of a
// 64-byte load: qword q gathers the 8 bytes from the one holding index 8q's first bit, and byte
// t of it shifts that index's first bit down to bit 0.
struct PackedControls {
  alignas(64) std::uint8_t perm[8][64];
  alignas(64) std::uint8_t shift[8][64];
  PackedControls() = default;
  explicit PackedControls(int b) {
    for (int off = 0; off < 8; ++off)
      for (int q = 0; q < 8; ++q) {
        const int B = (off + 8 * q * b) >> 3;
        for (int t = 0; t < 8; ++t) {
          perm[off][8 * q + t] = static_cast<std::uint8_t>(B + t);
          shift[off][8 * q + t] = static_cast<std::uint8_t>(off + (8 * q + t) * b - 8 * B);
        }
      }
  }
};

enum class Lookup { one, pair, two_pairs };  // b ≤ 6, b = 7, b = 8

template <Lookup K>
BAP_AVX512 inline __m512i plane(__m512i ix, __m512i t0, __m512i t1, __m512i t2, __m512i t3, __mmask64 high) {
  if constexpr (K == Lookup::one) {
    (void)t1, (void)t2, (void)t3, (void)high;
    return _mm512_permutexvar_epi8(ix, t0);
  } else if constexpr (K == Lookup::pair) {
    (void)t2, (void)t3, (void)high;
    return _mm512_permutex2var_epi8(t0, ix, t1);
  } else {
    return _mm512_mask_blend_epi8(high, _mm512_permutex2var_epi8(t0, ix, t1), _mm512_permutex2var_epi8(t2, ix, t3));
  }
}

// Row r's float columns, X itself.
BAP_AVX512 inline void copy_floats(const SegmentArgs& a, std::size_t r) {
  const std::size_t fdf = a.fdf;
  const std::byte* f = a.floats + r * fdf * 4;
  float* x = a.out + r * a.m;
  for (std::size_t c = 0; c < fdf; c += 16) {
    const __mmask16 kf = static_cast<__mmask16>(fdf - c >= 16 ? 0xffffu : (1u << (fdf - c)) - 1);
    _mm512_mask_storeu_ps(x + c, kf, _mm512_maskz_loadu_ps(kf, f + 4 * c));
  }
}

template <Lookup K, bool Packed>
BAP_AVX512 std::uint32_t segment(const SegmentArgs& a) {
  const int b = a.bits;
  const std::size_t m = a.m, fdf = a.fdf, w = m - fdf, K_entries = std::size_t{1} << b;
  // The table as byte planes: pl[p][t] = byte p of entry t; entries past 2^b are 0 (never chosen).
  alignas(64) std::uint8_t pl[4][256];
  const std::size_t planes_len = K == Lookup::one ? 64 : K == Lookup::pair ? 128 : 256;
  for (std::size_t t = 0; t < planes_len; t += 16) {
    const std::size_t live = t < K_entries ? std::min<std::size_t>(16, K_entries - t) : 0;
    const __m512i v = _mm512_maskz_loadu_epi32(static_cast<__mmask16>((1u << live) - 1), a.table + 4 * t);
    for (int p = 0; p < 4; ++p)
      _mm_store_si128(reinterpret_cast<__m128i*>(&pl[p][t]), _mm512_cvtepi32_epi8(_mm512_srli_epi32(v, 8 * p)));
  }
  __m512i T[4][4];
  for (int p = 0; p < 4; ++p)
    for (std::size_t q = 0; q < 4; ++q)
      T[p][q] = q * 64 < planes_len ? _mm512_load_si512(&pl[p][q * 64]) : _mm512_setzero_si512();
  const __m512i order = _mm512_load_si512(kColumnOrder.data());
  const __m512i mask = _mm512_set1_epi8(static_cast<char>(K_entries - 1));
  // Built once per process (b ≤ 7): 1 KiB each, too costly to redo per segment.
  static const std::array<PackedControls, 8> controls = [] {
    std::array<PackedControls, 8> c{};
    for (int bits = 1; bits < 8; ++bits) c[static_cast<std::size_t>(bits)] = PackedControls(bits);
    return c;
  }();
  [[maybe_unused]] const PackedControls* ctl = &controls[static_cast<std::size_t>(b & 7)];
  __m512i seen = _mm512_setzero_si512();
  if (w == 0)
    for (std::size_t r = 0; r < a.rows; ++r) copy_floats(a, r);

  for (std::size_t c0 = 0; c0 < w; c0 += 64) {
    const std::size_t nc = std::min<std::size_t>(64, w - c0);
    const __mmask64 live = nc == 64 ? ~__mmask64{0} : (__mmask64{1} << nc) - 1;
    __mmask16 ks[4];
    __m512 acc[4];
    for (int k = 0; k < 4; ++k) {
      ks[k] = static_cast<__mmask16>(live >> (16 * k));
      acc[k] = _mm512_maskz_loadu_ps(ks[k], a.prev + fdf + c0 + 16 * k);
    }
    for (std::size_t r = 0; r < a.rows; ++r) {
      float* x = a.out + r * m;
      if (c0 == 0) copy_floats(a, r);
      __m512i raw;
      if constexpr (Packed) {
        const std::size_t s = (r * w + c0) * static_cast<std::size_t>(b), off = s & 7;
        const std::size_t nbytes = (off + nc * static_cast<std::size_t>(b) + 7) >> 3;
        const __mmask64 kb = nbytes >= 64 ? ~__mmask64{0} : (__mmask64{1} << nbytes) - 1;
        const __m512i bytes = _mm512_maskz_loadu_epi8(kb, a.indices + (s >> 3));
        raw = _mm512_multishift_epi64_epi8(_mm512_load_si512(ctl->shift[off]),
                                           _mm512_permutexvar_epi8(_mm512_load_si512(ctl->perm[off]), bytes));
      } else {
        raw = _mm512_maskz_loadu_epi8(live, a.indices + r * w + c0);
        seen = _mm512_or_si512(seen, raw);
      }
      const __m512i ix = _mm512_permutexvar_epi8(order, _mm512_and_si512(raw, mask));
      const __mmask64 high = _mm512_movepi8_mask(ix);
      const __m512i p0 = plane<K>(ix, T[0][0], T[0][1], T[0][2], T[0][3], high);
      const __m512i p1 = plane<K>(ix, T[1][0], T[1][1], T[1][2], T[1][3], high);
      const __m512i p2 = plane<K>(ix, T[2][0], T[2][1], T[2][2], T[2][3], high);
      const __m512i p3 = plane<K>(ix, T[3][0], T[3][1], T[3][2], T[3][3], high);
      const __m512i lo01 = _mm512_unpacklo_epi8(p0, p1), hi01 = _mm512_unpackhi_epi8(p0, p1);
      const __m512i lo23 = _mm512_unpacklo_epi8(p2, p3), hi23 = _mm512_unpackhi_epi8(p2, p3);
      acc[0] = _mm512_add_ps(acc[0], _mm512_castsi512_ps(_mm512_unpacklo_epi16(lo01, lo23)));
      acc[1] = _mm512_add_ps(acc[1], _mm512_castsi512_ps(_mm512_unpackhi_epi16(lo01, lo23)));
      acc[2] = _mm512_add_ps(acc[2], _mm512_castsi512_ps(_mm512_unpacklo_epi16(hi01, hi23)));
      acc[3] = _mm512_add_ps(acc[3], _mm512_castsi512_ps(_mm512_unpackhi_epi16(hi01, hi23)));
      for (int k = 0; k < 4; ++k) _mm512_mask_storeu_ps(x + fdf + c0 + 16 * k, ks[k], acc[k]);
    }
  }
  const std::uint32_t v = static_cast<std::uint32_t>(_mm512_reduce_or_epi32(seen));
  return (v | v >> 8 | v >> 16 | v >> 24) & 0xffu;
}

template <bool Packed>
std::uint32_t by_bits(const SegmentArgs& a) {
  if (a.bits <= 6) return segment<Lookup::one, Packed>(a);
  if (a.bits == 7) return segment<Lookup::pair, Packed>(a);
  return segment<Lookup::two_pairs, Packed>(a);
}

}  // namespace

std::uint32_t decode_segment_avx512(const SegmentArgs& a) {
  if (a.bits > 8 || a.layout == Layout::u16) return decode_segment_avx2(a);
  // b = 8 packed is the byte layout bit for bit.
  if (a.layout == Layout::packed && a.bits < 8) return by_bits<true>(a);
  return by_bits<false>(a);
}

}  // namespace bap::bapindex::impl
