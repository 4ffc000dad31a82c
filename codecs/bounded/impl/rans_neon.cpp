// The NEON symbol decoder (aarch64 builds only): the 16 rANS lanes in four registers of four, the
// model lookup lane by lane (NEON has no gather), the refill as a byte shuffle (TBL) of the next
// four words by a table indexed with the 4-bit mask of the lanes that refill. Lanes refill in the
// order 0..15, as in the scalar loop, so the output is identical to it (tests/bounded/test_bounded_neon.cpp).
#include <arm_neon.h>

#include <array>
#include <bit>
#include <cstring>

#include "codecs/bounded/impl/container.h"
#include "codecs/bounded/impl/decoder.h"
#include "codecs/bounded/impl/models.h"

namespace bap::bounded::impl {
namespace {

// For each 4-bit mask of lanes that refill, the bytes each 32-bit lane takes from the next four
// 16-bit words: the k-th set lane the k-th word in its low half; 0xff (TBL's zero) elsewhere.
const std::array<std::array<std::uint8_t, 16>, 16>& refill_shuffles() {
  static const auto table = [] {
    std::array<std::array<std::uint8_t, 16>, 16> t{};
    for (int mask = 0; mask < 16; ++mask) {
      int k = 0;
      for (int l = 0; l < 4; ++l) {
        const bool on = (mask >> l) & 1;
        t[mask][4 * l + 0] = on ? static_cast<std::uint8_t>(2 * k) : 0xff;
        t[mask][4 * l + 1] = on ? static_cast<std::uint8_t>(2 * k + 1) : 0xff;
        t[mask][4 * l + 2] = t[mask][4 * l + 3] = 0xff;
        k += on;
      }
    }
    return t;
  }();
  return table;
}

inline uint32x4_t refill(uint32x4_t x, const std::byte*& w) {
  const uint32x4_t need = vcltq_u32(x, vdupq_n_u32(kRansLow));
  const uint32x4_t bit = {1, 2, 4, 8};
  const auto mask = static_cast<unsigned>(vaddvq_u32(vandq_u32(need, bit)));
  if (!mask) return x;
  std::uint8_t words[16] = {};
  std::memcpy(words, w, 8);  // 64 bytes remain (the caller's condition)
  const uint8x16_t placed = vqtbl1q_u8(vld1q_u8(words), vld1q_u8(refill_shuffles()[mask].data()));
  w += 2 * std::popcount(mask);
  return vbslq_u32(need, vorrq_u32(vshlq_n_u32(x, 16), vreinterpretq_u32_u8(placed)), x);
}

// The model entries of four lanes: table0[tab[l] + (x_l & (kProbScale − 1))].
inline uint32x4_t lookup(const std::uint32_t* table0, const std::int32_t* tab, uint32x4_t x) {
  const uint32x4_t at = vaddq_u32(vreinterpretq_u32_s32(vld1q_s32(tab)), vandq_u32(x, vdupq_n_u32(kProbScale - 1)));
  uint32x4_t e = vdupq_n_u32(0);
  e = vld1q_lane_u32(table0 + vgetq_lane_u32(at, 0), e, 0);
  e = vld1q_lane_u32(table0 + vgetq_lane_u32(at, 1), e, 1);
  e = vld1q_lane_u32(table0 + vgetq_lane_u32(at, 2), e, 2);
  e = vld1q_lane_u32(table0 + vgetq_lane_u32(at, 3), e, 3);
  return e;
}

}  // namespace

std::size_t decode_groups_neon(std::uint32_t* xs, const std::byte*& w, const std::byte* end, std::size_t i,
                               std::size_t count, std::uint32_t& c, std::uint32_t m, const LaneColumns& lc,
                               std::uint32_t* z, Raw& raw) {
  const std::uint32_t* table0 = models()[0].table.data();
  const uint32x4_t slot_mask = vdupq_n_u32(kProbScale - 1);
  const uint32x4_t one = vdupq_n_u32(1);
  const int32x4_t prob_bits = vdupq_n_s32(kProbBits);
  uint32x4_t x[4];
  for (int q = 0; q < 4; ++q) x[q] = vld1q_u32(xs + 4 * q);
  // Two refills of at most 16 words per group: 64 bytes must remain.
  for (; i + kLanes <= count && end - w >= 64; i += kLanes) {
    const std::int32_t* tab = lc.table.data() + c;
    const std::int32_t* sh = lc.shift.data() + c;
    const std::int32_t* es = lc.escape.data() + c;
    int32x4_t s[4];
    uint32x4_t h[4], lo[4];
    // High parts: table walks, then every lane's refill in lane order.
    for (int q = 0; q < 4; ++q) {
      s[q] = vld1q_s32(sh + 4 * q);
      const uint32x4_t e = lookup(table0, tab + 4 * q, x[q]);
      h[q] = vandq_u32(e, vdupq_n_u32(0xff));
      x[q] = vaddq_u32(vmulq_u32(vandq_u32(vshrq_n_u32(e, 8), vdupq_n_u32(0xfff)), vshrq_n_u32(x[q], kProbBits)),
                       vshrq_n_u32(e, 20));
    }
    for (int q = 0; q < 4; ++q) x[q] = refill(x[q], w);
    // Low bits: uniform, the identity where there are none (shift = kProbBits).
    for (int q = 0; q < 4; ++q) {
      lo[q] = vshlq_u32(vandq_u32(x[q], slot_mask), vnegq_s32(s[q]));
      x[q] = vaddq_u32(vshlq_u32(vshrq_n_u32(x[q], kProbBits), s[q]),
                       vandq_u32(x[q], vsubq_u32(vshlq_u32(one, s[q]), one)));
    }
    for (int q = 0; q < 4; ++q) x[q] = refill(x[q], w);
    uint32x4_t any = vdupq_n_u32(0);
    uint32x4_t esc[4];
    for (int q = 0; q < 4; ++q) {
      esc[q] = vceqq_u32(h[q], vreinterpretq_u32_s32(vld1q_s32(es + 4 * q)));
      any = vorrq_u32(any, esc[q]);
    }
    if (vmaxvq_u32(any)) [[unlikely]] {
      alignas(16) std::uint32_t hv[16], ev[16];
      for (int q = 0; q < 4; ++q) vst1q_u32(hv + 4 * q, h[q]), vst1q_u32(ev + 4 * q, esc[q]);
      for (int l = 0; l < 16; ++l)
        if (ev[l]) hv[l] = raw.varint();
      for (int q = 0; q < 4; ++q) h[q] = vld1q_u32(hv + 4 * q);
    }
    for (int q = 0; q < 4; ++q)
      vst1q_u32(z + i + 4 * static_cast<std::size_t>(q), vorrq_u32(vshlq_u32(h[q], vsubq_s32(prob_bits, s[q])), lo[q]));
    c += kLanes;
    while (c >= m) c -= m;
  }
  for (int q = 0; q < 4; ++q) vst1q_u32(xs + 4 * q, x[q]);
  return i;
}

}  // namespace bap::bounded::impl
