#pragma once
// What the scalar, AVX2, AVX-512 and NEON block decoders share: the stream's
// per-column constants, padded to whole 16-column groups, and one signature.
// Every kernel gives the same bits.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codecs/bounded_pack/impl/format.h"

namespace bap::bounded_pack::impl {

// Where the values of a row of `width`-bit fields starting at `bit` lie, for
// the SIMD loads: per group of `lanes` columns, the byte its window starts at,
// and per lane the byte of its value in that window (a byte-permute index: four
// bytes a lane, 0x03020100 + 0x01010101·at), its shift, its mask.
// lanes is 4 or 16. The four arrays share one allocation (a decode's fixed
// cost is partly its allocations).
struct RowUnpack {
  std::uint32_t *window = nullptr;                         // per group
  std::uint32_t *bytes = nullptr, *shift = nullptr, *mask = nullptr; // padded;
  // bytes: four permute indices a lane
  void build(const std::uint32_t *bit, const std::uint32_t *width,
             std::uint32_t m, std::uint32_t padded, std::uint32_t lanes);
  // The same into `at` (words(padded, lanes) entries the caller owns): the
  // stream plan's unpacks share its one allocation.
  void build_at(std::uint32_t *at, const std::uint32_t *bit,
                const std::uint32_t *width, std::uint32_t m,
                std::uint32_t padded, std::uint32_t lanes);
  static std::size_t words(std::uint32_t padded, std::uint32_t lanes) {
    return (padded >> (lanes == 16 ? 4 : 2)) + 3 * std::size_t{padded};
  }
  // Column by column (the stream plan's one pass over the columns): attach to
  // `at` (words() zeroed entries), then set columns 0, 1, ... in order.
  void attach(std::uint32_t *at, std::uint32_t padded, std::uint32_t lanes) {
    window = at;
    bytes = window + (padded >> (lanes == 16 ? 4 : 2));
    shift = bytes + padded;
    mask = shift + padded;
    for (std::uint32_t c = 0; c < padded; ++c)
      bytes[c] = 0x03020100u;
  }
  void set(std::uint32_t c, std::uint32_t bit, std::uint32_t width,
           std::uint32_t lanes) {
    const std::uint32_t g = c >> (lanes == 16 ? 4 : 2);
    if ((c & (lanes - 1)) == 0)
      window[g] = bit >> 3;
    bytes[c] = 0x03020100u + 0x01010101u * ((bit >> 3) - window[g]);
    shift[c] = bit & 7;
    mask[c] = (1u << width) - 1;
  }
  RowUnpack() = default;
  RowUnpack(const RowUnpack &) = delete; // the pointers are into store
  RowUnpack &operator=(const RowUnpack &) = delete;

private:
  std::vector<std::uint32_t> store;
};

struct StreamPlan {
  std::uint32_t m = 0, padded = 0;  // dofs, rounded up to 16
  std::vector<float> step;          // padded; 0 past m
  std::vector<std::uint32_t> arena; // the arrays below, one allocation
  std::uint32_t *kmin,
      *order2; // padded; order2 all ones (linear extrapolation) or 0
  std::uint32_t *base_bit, *base_width, *width_bit, *width_bits, *floor,
      *bias_bit; // padded; 0 past m (base_bit .. width_bits: all 0 in a plan
                 // of 16 lanes, whose kernel reads base and widths)
  // The first and width rows' unpacks in groups of `lanes` columns (16:
  // AVX-512, 4: AVX2 and NEON; 0: none).
  RowUnpack base, widths;
  std::uint32_t width_row_bytes = 0, base_row_bytes = 0;
  StreamPlan(const Header &h, std::uint32_t lanes);
};

// The prediction state of one block's columns, and its residual layout.
struct BlockState {
  std::vector<std::uint32_t> k1, k2; // padded
  // padded: each residual's bit offset in its row, width and bias
  std::vector<std::uint32_t> bit, width, bias;
  RowUnpack rows4; // the residual rows' unpack in groups of 4 (AVX2)
  // The AVX-512 kernel keeps its state in registers and needs none of this
  // (lanes 16).
  BlockState(const StreamPlan &p, std::uint32_t lanes) {
    if (lanes == 16)
      return;
    k1.resize(p.padded);
    k2.resize(p.padded);
    bit.resize(p.padded);
    width.resize(p.padded);
    bias.resize(p.padded);
  }
};

// A block's residual widths (floor + the field's excess), biases (⌊2^w / 2⌋ −
// the field's bias bit) and bit offsets into st; returns a row's bytes.
inline std::uint32_t residual_layout(const StreamPlan &p,
                                     const std::byte *width_row,
                                     BlockState &st) {
  std::uint32_t at = 0;
  for (std::uint32_t c = 0; c < p.m; ++c) {
    const std::uint32_t f = field(width_row, p.width_bit[c], p.width_bits[c]);
    st.width[c] = p.floor[c] + (f >> p.bias_bit[c]);
    st.bias[c] = ((1u << st.width[c]) >> 1) - (f & p.bias_bit[c]);
    st.bit[c] = at;
    at += st.width[c];
  }
  return (at + 7) / 8;
}

// Decodes rows 0..last of the block at `block` (its width row), writing row i
// to out + (i − from)·m for from ≤ i ≤ last. A SIMD kernel may read up to
// kSimdOverread bytes past the block's last byte.
using BlockKernel = void (*)(const StreamPlan &p, const std::byte *block,
                             std::uint32_t last, std::uint32_t from, float *out,
                             BlockState &st);
void decode_block_scalar(const StreamPlan &p, const std::byte *block,
                         std::uint32_t last, std::uint32_t from, float *out,
                         BlockState &st);
void decode_block_avx2(const StreamPlan &p, const std::byte *block,
                       std::uint32_t last, std::uint32_t from, float *out,
                       BlockState &st);
void decode_block_avx512(const StreamPlan &p, const std::byte *block,
                         std::uint32_t last, std::uint32_t from, float *out,
                         BlockState &st);
void decode_block_neon(const StreamPlan &p, const std::byte *block,
                       std::uint32_t last, std::uint32_t from, float *out,
                       BlockState &st); // aarch64 builds only
bool have_avx512_vbmi(); // F, BW, VL and VBMI
inline constexpr std::size_t kSimdOverread = 64;

} // namespace bap::bounded_pack::impl
