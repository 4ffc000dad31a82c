// The scalar reference: one u32 load, a shift, a mask and the bias a value.
#include "codecs/bounded/impl/steps.h"
#include "codecs/bounded_pack/impl/kernels.h"
#include <algorithm>

#include "base/bytes.h"

namespace bap::bounded_pack::impl {

void RowUnpack::build(const std::uint32_t *bit, const std::uint32_t *width,
                      std::uint32_t m, std::uint32_t padded,
                      std::uint32_t lanes) {
  store.resize(words(padded, lanes)); // the same size every block
  build_at(store.data(), bit, width, m, padded, lanes);
}

void RowUnpack::build_at(std::uint32_t *at, const std::uint32_t *bit,
                         const std::uint32_t *width, std::uint32_t m,
                         std::uint32_t padded, std::uint32_t lanes) {
  const std::uint32_t log2 = lanes == 16 ? 4 : 2, groups = padded >> log2;
  window = at;
  bytes = window + groups;
  shift = bytes + padded;
  mask = shift + padded;
  // Columns m.. (the padding) only: the loop below writes every other entry.
  std::fill(window + ((m + lanes - 1) >> log2), window + groups, 0u);
  std::fill(bytes + m, bytes + padded, 0x03020100u);
  std::fill(shift + m, shift + padded, 0u);
  std::fill(mask + m, mask + padded, 0u);
  for (std::uint32_t g = 0, c0 = 0; c0 < m; ++g, c0 += lanes) {
    const std::uint32_t w = bit[c0] >> 3, end = std::min(m, c0 + lanes);
    window[g] = w;
    for (std::uint32_t c = c0; c < end; ++c) {
      bytes[c] = 0x03020100u + 0x01010101u * ((bit[c] >> 3) - w);
      shift[c] = bit[c] & 7;
      mask[c] = (1u << width[c]) - 1;
    }
  }
}

StreamPlan::StreamPlan(const Header &h, std::uint32_t lanes)
    : m(h.dofs), padded((h.dofs + 15) / 16 * 16) {
  step.assign(padded, 0.0f);
  // One allocation: the eight column arrays, then the first and (AVX-512) the
  // width rows' unpacks.
  const std::size_t unpack = lanes ? RowUnpack::words(padded, lanes) : 0;
  arena.assign(8 * std::size_t{padded} + unpack * (lanes == 16 ? 2 : 1), 0);
  std::uint32_t *a = arena.data();
  for (std::uint32_t **v : {&kmin, &order2, &base_bit, &base_width, &width_bit,
                            &width_bits, &floor, &bias_bit}) {
    *v = a;
    a += padded;
  }
  std::uint32_t *at = arena.data() + 8 * std::size_t{padded};
  if (lanes)
    base.attach(at, padded, lanes);
  if (lanes == 16) // the others lay out the residuals by residual_layout
    widths.attach(at + unpack, padded, lanes);
  std::uint32_t bit = 0, wbit = 0;
  for (std::uint32_t c = 0; c < m; ++c) {
    const Column &col = h.column[c];
    step[c] =
        static_cast<float>(bounded::impl::step_of(h.step_base, col.step_code));
    kmin[c] = static_cast<std::uint32_t>(col.kmin);
    order2[c] = (col.flags & kOrder2) ? ~0u : 0u;
    if (lanes != 16) { // the AVX-512 kernel reads the unpacks instead
      base_bit[c] = bit;
      base_width[c] = col.base_width;
      width_bit[c] = wbit;
      width_bits[c] = col.width_bits();
    }
    floor[c] = col.width_floor;
    bias_bit[c] = col.bias_bit();
    if (lanes)
      base.set(c, bit, col.base_width, lanes);
    if (lanes == 16)
      widths.set(c, wbit, col.width_bits(), lanes);
    bit += col.base_width;
    wbit += col.width_bits();
  }
  width_row_bytes = (wbit + 7) / 8;
  base_row_bytes = (bit + 7) / 8;
}

void decode_block_scalar(const StreamPlan &p, const std::byte *block,
                         std::uint32_t last, std::uint32_t from, float *out,
                         BlockState &st) {
  const std::uint32_t m = p.m;
  const std::uint32_t row_bytes = residual_layout(p, block, st);
  const std::byte *row = block + p.width_row_bytes;
  std::uint32_t *k1 = st.k1.data();
  std::uint32_t *k2 = st.k2.data();
  for (std::uint32_t c = 0; c < m; ++c)
    k1[c] = k2[c] = p.kmin[c] + field(row, p.base_bit[c], p.base_width[c]);
  row += p.base_row_bytes;
  if (from == 0)
    for (std::uint32_t c = 0; c < m; ++c)
      out[c] = static_cast<float>(static_cast<std::int32_t>(k1[c])) * p.step[c];
  for (std::uint32_t i = 1; i <= last; ++i, row += row_bytes) {
    for (std::uint32_t c = 0; c < m; ++c) {
      const std::uint32_t r = field(row, st.bit[c], st.width[c]) - st.bias[c];
      const std::uint32_t a = k1[c], k = a + (p.order2[c] & (a - k2[c])) + r;
      k2[c] = a;
      k1[c] = k;
    }
    if (i >= from) {
      float *o = out + std::size_t{i - from} * m;
      for (std::uint32_t c = 0; c < m; ++c)
        o[c] = static_cast<float>(static_cast<std::int32_t>(k1[c])) * p.step[c];
    }
  }
}

} // namespace bap::bounded_pack::impl
