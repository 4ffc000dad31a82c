// The NEON block decoder: 4 columns a register. Each quad loads the 16 bytes from its first value;
// a table lookup (tbl) puts each value's four bytes in its lane, a variable shift (ushl by a
// negative count), a mask and the bias finish the unpack, as the AVX2 loop's halves do.
// The aarch64 build's choice (every aarch64 CPU has NEON); the same bits as the scalar loop.
#include <arm_neon.h>

#include "codecs/bounded_pack/impl/kernels.h"

namespace bap::bounded_pack::impl {
namespace {

// Lanes 4q..4q+3 of a padded per-column vector.
inline uint32x4_t quad(const std::uint32_t *v, std::uint32_t q) {
  return vld1q_u32(v + 4 * q);
}

// Columns 4q..4q+3 of the row at `row`, by the window and lanes of `u`.
inline uint32x4_t fields(const std::byte *row, const RowUnpack &u,
                         std::uint32_t q) {
  const uint8x16_t window =
      vld1q_u8(reinterpret_cast<const std::uint8_t *>(row + u.window[q]));
  const uint32x4_t picked = vreinterpretq_u32_u8(
      vqtbl1q_u8(window, vreinterpretq_u8_u32(quad(u.bytes, q))));
  const int32x4_t right =
      vnegq_s32(vreinterpretq_s32_u32(quad(u.shift, q)));
  return vandq_u32(vshlq_u32(picked, right), quad(u.mask, q));
}

inline void store_values(uint32x4_t k, const float *step, float *out,
                         std::uint32_t lanes) {
  const float32x4_t v =
      vmulq_f32(vcvtq_f32_s32(vreinterpretq_s32_u32(k)), vld1q_f32(step));
  if (lanes >= 4) {
    vst1q_f32(out, v);
    return;
  }
  float tail[4];
  vst1q_f32(tail, v);
  for (std::uint32_t i = 0; i < lanes; ++i)
    out[i] = tail[i];
}

} // namespace

void decode_block_neon(const StreamPlan &p, const std::byte *block,
                       std::uint32_t last, std::uint32_t from, float *out,
                       BlockState &st) {
  const std::uint32_t m = p.m, quads = (m + 3) / 4;
  const std::uint32_t row_bytes = residual_layout(p, block, st);
  st.rows4.build(st.bit.data(), st.width.data(), m, p.padded, 4);
  const std::byte *row = block + p.width_row_bytes;
  // k1: the last k; d: the last step k1 − k2 (0 on the block's first frame).
  uint32x4_t k1[kMaxDofs / 4], d[kMaxDofs / 4];
  for (std::uint32_t q = 0; q < quads; ++q) {
    k1[q] = vaddq_u32(fields(row, p.base, q), quad(p.kmin, q));
    d[q] = vdupq_n_u32(0);
    if (from == 0)
      store_values(k1[q], p.step.data() + 4 * q, out + 4 * q, m - 4 * q);
  }
  row += p.base_row_bytes;
  for (std::uint32_t i = 1; i <= last; ++i, row += row_bytes) {
    for (std::uint32_t q = 0; q < quads; ++q) {
      const uint32x4_t r =
          vsubq_u32(fields(row, st.rows4, q), quad(st.bias.data(), q));
      d[q] = vaddq_u32(r, vandq_u32(quad(p.order2, q), d[q]));
      k1[q] = vaddq_u32(k1[q], d[q]);
      if (i >= from)
        store_values(k1[q], p.step.data() + 4 * q,
                     out + std::size_t{i - from} * m + 4 * q, m - 4 * q);
    }
  }
}

} // namespace bap::bounded_pack::impl
