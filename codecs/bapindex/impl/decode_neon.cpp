// NEON decoder loop (aarch64 builds only; Advanced SIMD is part of the base architecture). For the
// byte layout with b ≤ 8 the table is held as four byte planes (byte p of every entry), so a plane
// lookup of 16 indices is one TBL over 64 entries (b ≤ 6), or a TBL and up to three TBX on the
// index less 64, 128, 192 (b = 7, 8); two rounds of zips put the planes back together as 4 × 4
// floats, added to the previous row. The other layouts (u16, packed) fetch the four entries of a
// vector one lane at a time. Every path does scalar's float additions, one per value, in IEEE
// single precision (FPCR.FZ is clear on Linux), so X̂ is bit-identical (tests/bapindex/neon_test.cpp).
#include <arm_neon.h>

#include <algorithm>
#include <cstring>

#include "codecs/bapindex/impl/decode_kernels.h"
#include "base/bytes.h"

namespace bap::bapindex::impl {

namespace {

// The table's four byte planes, 256 entries each (zero past 2^b), as TBL's 64-byte sources.
struct Planes {
  uint8x16x4_t chunk[4][4];  // [plane][entries 64q .. 64q + 63]
  int chunks;                // 64-entry chunks in use: 1 for b ≤ 6, 2 for b = 7, 4 for b = 8
};

Planes planes_of(const std::byte* table, int bits) {
  alignas(16) std::uint8_t bytes[4][256] = {};
  const std::size_t K = std::size_t{1} << bits;
  for (std::size_t t = 0; t < K; ++t) {
    const std::uint32_t v = load_le<std::uint32_t>(table + 4 * t);
    for (int p = 0; p < 4; ++p) bytes[p][t] = static_cast<std::uint8_t>(v >> (8 * p));
  }
  Planes pl;
  pl.chunks = bits <= 6 ? 1 : bits == 7 ? 2 : 4;
  for (int p = 0; p < 4; ++p)
    for (int q = 0; q < pl.chunks; ++q) pl.chunk[p][q] = vld1q_u8_x4(bytes[p] + 64 * q);
  return pl;
}

// Byte p of the entries at the (masked) indices k: TBL gives 0 for an index ≥ 64, TBX leaves the
// lane as it is, so each index is looked up in exactly its own chunk.
inline uint8x16_t plane_lookup(const Planes& pl, int p, uint8x16_t k) {
  uint8x16_t out = vqtbl4q_u8(pl.chunk[p][0], k);
  for (int q = 1; q < pl.chunks; ++q)
    out = vqtbx4q_u8(out, pl.chunk[p][q], vsubq_u8(k, vdupq_n_u8(static_cast<std::uint8_t>(64 * q))));
  return out;
}

// Byte layout, b ≤ 8: 16 columns a step, the rest of a row one value at a time as the scalar loop.
std::uint32_t segment_bytes(const SegmentArgs& a) {
  const Planes pl = planes_of(a.table, a.bits);
  const auto mask8 = static_cast<std::uint8_t>((1u << a.bits) - 1);
  const uint8x16_t mask = vdupq_n_u8(mask8);
  const std::size_t m = a.m, fdf = a.fdf, w = m - fdf;
  uint8x16_t acc = vdupq_n_u8(0);
  std::uint32_t tail_acc = 0;
  for (std::size_t r = 0; r < a.rows; ++r) {
    float* x = a.out + r * m;
    std::memcpy(x, a.floats + r * fdf * 4, fdf * 4);
    const float* p = r == 0 ? a.prev : x - m;
    const auto* idx = reinterpret_cast<const std::uint8_t*>(a.indices) + r * w;
    std::size_t c = 0;
    for (; c + 16 <= w; c += 16) {
      const uint8x16_t raw = vld1q_u8(idx + c);
      acc = vorrq_u8(acc, raw);
      const uint8x16_t k = vandq_u8(raw, mask);
      const uint8x16_t b0 = plane_lookup(pl, 0, k), b1 = plane_lookup(pl, 1, k);
      const uint8x16_t b2 = plane_lookup(pl, 2, k), b3 = plane_lookup(pl, 3, k);
      const uint16x8_t lo0 = vreinterpretq_u16_u8(vzip1q_u8(b0, b1)), lo1 = vreinterpretq_u16_u8(vzip2q_u8(b0, b1));
      const uint16x8_t hi0 = vreinterpretq_u16_u8(vzip1q_u8(b2, b3)), hi1 = vreinterpretq_u16_u8(vzip2q_u8(b2, b3));
      const float32x4_t t[4] = {vreinterpretq_f32_u16(vzip1q_u16(lo0, hi0)), vreinterpretq_f32_u16(vzip2q_u16(lo0, hi0)),
                                vreinterpretq_f32_u16(vzip1q_u16(lo1, hi1)), vreinterpretq_f32_u16(vzip2q_u16(lo1, hi1))};
      for (int q = 0; q < 4; ++q) {
        const std::size_t at = fdf + c + 4 * static_cast<std::size_t>(q);
        vst1q_f32(x + at, vaddq_f32(vld1q_f32(p + at), t[q]));
      }
    }
    for (; c < w; ++c) {
      const std::uint32_t k = idx[c];
      tail_acc |= k;
      x[fdf + c] = p[fdf + c] + load_le<float>(a.table + 4 * (k & mask8));
    }
  }
  alignas(16) std::uint8_t lanes[16];
  vst1q_u8(lanes, acc);
  for (std::uint8_t v : lanes) tail_acc |= v;
  return tail_acc;
}

// Any layout: four columns a step, the entries fetched lane by lane.
template <Layout L>
std::uint32_t segment_lanes(const SegmentArgs& a) {
  const std::uint32_t mask = (1u << a.bits) - 1;
  const std::size_t m = a.m, fdf = a.fdf, w = m - fdf;
  const float* table = reinterpret_cast<const float*>(a.table);
  std::uint32_t acc = 0;
  for (std::size_t r = 0; r < a.rows; ++r) {
    float* x = a.out + r * m;
    std::memcpy(x, a.floats + r * fdf * 4, fdf * 4);
    const float* p = r == 0 ? a.prev : x - m;
    std::size_t c = 0;
    for (; c + 4 <= w; c += 4) {
      std::uint32_t k[4];
      for (int l = 0; l < 4; ++l) {
        k[l] = index_at<L>(a.indices, r * w + c + static_cast<std::size_t>(l), a.bits, mask);
        acc |= k[l];
      }
      float32x4_t t = vdupq_n_f32(0);
      t = vld1q_lane_f32(table + (k[0] & mask), t, 0);
      t = vld1q_lane_f32(table + (k[1] & mask), t, 1);
      t = vld1q_lane_f32(table + (k[2] & mask), t, 2);
      t = vld1q_lane_f32(table + (k[3] & mask), t, 3);
      vst1q_f32(x + fdf + c, vaddq_f32(vld1q_f32(p + fdf + c), t));
    }
    for (; c < w; ++c) {
      const std::uint32_t k = index_at<L>(a.indices, r * w + c, a.bits, mask);
      acc |= k;
      x[fdf + c] = p[fdf + c] + load_le<float>(a.table + 4 * (k & mask));
    }
  }
  return acc;
}

}  // namespace

std::uint32_t decode_segment_neon(const SegmentArgs& a) {
  switch (a.layout) {
    case Layout::u8: return a.bits <= 8 ? segment_bytes(a) : segment_lanes<Layout::u8>(a);
    case Layout::u16: return segment_lanes<Layout::u16>(a);
    case Layout::packed: break;
  }
  return segment_lanes<Layout::packed>(a);
}

}  // namespace bap::bapindex::impl
