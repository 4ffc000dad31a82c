#include "codecs/bounded_pack/impl/format.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "codecs/bounded_pack/bounded_pack.h"
#include "base/bytes.h"
#include "base/arch.h"
#include "base/checksum.h"

namespace bap::bounded_pack::impl {
namespace {
// XXH3's low 32 bits: several times faster than XXH32 here, and the whole
// stream is hashed every decode.
const bounded::impl::HeadFormat kHead{
    kMagic,   kVersion,   "bounded-pack",        kMaxFrames,
    kMaxDofs, kMaxValues, kFixedHeaderBytes + 4, checksum_xxh3_32};
} // namespace

std::uint32_t block_count(std::uint32_t frames, std::uint32_t block) {
  return block == 0 ? 0
                    : static_cast<std::uint32_t>(
                          (std::uint64_t{frames} + block - 1) / block);
}

namespace {
// Σ_s 2^s · popcount(row word & mask_s) over the width row's words: its
// excesses' sum (parse_header). With the popcnt instruction where the CPU has
// it (the build targets baseline x86-64, whose std::popcount is a libgcc
// call).
template <int kWeights>
inline std::uint32_t weighted_bits(const std::byte *row, std::size_t bytes,
                                   const std::uint64_t *mask,
                                   std::size_t words, std::size_t stride) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i < words; ++i) {
    std::uint64_t v = 0;
    if (8 * i + 8 <= bytes)
      v = load_le<std::uint64_t>(row + 8 * i);
    else
      for (std::size_t j = 8 * i; j < bytes; ++j)
        v |= std::uint64_t{static_cast<std::uint8_t>(row[j])}
             << (8 * (j - 8 * i));
    for (int s = 0; s < kWeights; ++s)
      sum += static_cast<std::uint32_t>(std::popcount(v & mask[s * stride + i]))
             << s;
  }
  return sum;
}
using WeightedBits = std::uint32_t (*)(const std::byte *, std::size_t,
                                       const std::uint64_t *, std::size_t,
                                       std::size_t);
#if BAP_ARCH_X86_64
__attribute__((target("popcnt"))) std::uint32_t
weighted_bits_popcnt(const std::byte *row, std::size_t bytes,
                     const std::uint64_t *mask, std::size_t words,
                     std::size_t stride) {
  return weighted_bits<kMaxWidthBits>(row, bytes, mask, words, stride);
}
#endif
std::uint32_t weighted_bits_plain(const std::byte *row, std::size_t bytes,
                                  const std::uint64_t *mask,
                                  std::size_t words, std::size_t stride) {
  return weighted_bits<kMaxWidthBits>(row, bytes, mask, words, stride);
}
WeightedBits weighted_bits_here() {
#if BAP_ARCH_X86_64
  static const WeightedBits f = __builtin_cpu_supports("popcnt")
                                    ? weighted_bits_popcnt
                                    : weighted_bits_plain;
  return f;
#else
  return weighted_bits_plain;
#endif
}

template <class F> std::uint32_t row_bytes(const std::vector<Column> &cols, F f) {
  std::uint32_t bits = 0;
  for (const Column &c : cols)
    bits += f(c);
  return (bits + 7) / 8;
}
} // namespace

std::uint32_t Header::width_row_bytes() const {
  return row_bytes(column, [](const Column &c) { return c.width_bits(); });
}
std::uint32_t Header::base_row_bytes() const {
  return row_bytes(column, [](const Column &c) { return c.base_width; });
}


Encoded write_container(const Header &h, std::span<const std::byte> payload,
                        std::size_t width_bytes) {
  ByteWriter w;
  bounded::impl::write_head(w, kHead, h);
  w.put<std::uint32_t>(h.block);
  w.put<std::uint32_t>(h.blocks);
  w.put<std::uint32_t>(h.payload_bytes);
  bounded::impl::write_geometry(w, h);
  for (const Column &c : h.column) {
    w.put<std::uint8_t>(c.step_code);
    w.put<std::uint8_t>(c.flags);
    w.put<std::uint8_t>(c.base_width);
    w.put<std::uint8_t>(c.width_floor);
    w.put<std::int32_t>(c.kmin);
  }
  for (std::uint32_t at : h.block_at)
    w.put<std::uint32_t>(at);
  return bounded::impl::seal(w, kHead, payload, width_bytes);
}

Header parse_header(std::span<const std::byte> bytes, const std::string &file) {
  Header h;
  ByteReader r(bytes, file);
  bounded::impl::StreamHead &head = h;
  head = bounded::impl::read_head(r, bytes, kHead);
  h.block = r.get<std::uint32_t>("block length");
  h.blocks = r.get<std::uint32_t>("block count");
  if (h.block == 0 || h.block > kMaxBlock ||
      h.blocks != block_count(h.frames, h.block))
    r.fail_at(48,
              fmt::format("block length {} and count {} do not fit {} frames",
                          h.block, h.blocks, h.frames));
  h.payload_bytes = r.get<std::uint32_t>("payload size");
  // ≥ 4 left: read_head checked that the fixed header and trailer fit.
  bounded::impl::read_bone_count(r, h, r.remaining() - 4);

  // Everything below is sized by bones, dofs and blocks: check it fits the
  // file before reading it.
  const std::uint64_t records =
      std::uint64_t{h.bones} * bounded::impl::kBoneRecordBytes;
  const std::uint64_t tables =
      std::uint64_t{h.dofs} * kColumnBytes + std::uint64_t{h.blocks} * 4;
  if (records + tables + h.payload_bytes + 4 != r.remaining())
    r.fail_at(r.pos(), fmt::format("sizes disagree with the file: {} bytes of "
                                   "bone records, {} of column table and "
                                   "block offsets and {} of payload, but {} "
                                   "bytes left",
                                   records, tables, h.payload_bytes,
                                   r.remaining()));
  bounded::impl::skip_geometry(r, h);
  // The column table is the Column structs' own bytes (little-endian, packed):
  // one copy, then the checks.
  static_assert(sizeof(Column) == kColumnBytes &&
                std::is_trivially_copyable_v<Column>);
  const std::size_t table_at = r.pos();
  const auto table =
      r.get_bytes(std::size_t{h.dofs} * kColumnBytes, "column table");
  h.column.resize(h.dofs);
  std::memcpy(h.column.data(), table.data(), table.size());
  for (std::uint32_t c = 0; c < h.dofs; ++c) {
    const Column &col = h.column[c];
    const std::size_t where = table_at + kColumnBytes * c;
    if (col.flags & ~kKnownFlags)
      r.fail_at(where + 1,
                fmt::format("column {}: unknown flags 0x{:02x}", c, col.flags));
    if (col.base_width > kMaxWidth || col.width_floor > kMaxWidth)
      r.fail_at(where + 2,
                fmt::format("column {}: widths {} and {} above {} bits", c,
                            col.base_width, col.width_floor, kMaxWidth));
    // The widest residual a block can give the column is floor + 2^bits − 1.
    if (col.excess_bits() > kMaxWidthBits ||
        col.width_floor + (1u << col.excess_bits()) - 1 > kMaxWidth)
      r.fail_at(where + 1,
                fmt::format("column {}: width floor {} and {}-bit width "
                            "excess reach above {} bits",
                            c, col.width_floor, col.excess_bits(), kMaxWidth));
  }
  h.block_at.resize(h.blocks);
  const std::size_t offsets_at = r.pos();
  const auto offsets = r.get_bytes(std::size_t{h.blocks} * 4,
                                   "block offsets"); // sized by the check above
  std::memcpy(h.block_at.data(), offsets.data(), offsets.size());
  h.payload_at = r.pos();
  const std::byte *payload = bytes.data() + h.payload_at;
  // Each block's width row gives its residual row's bits: the floors plus the
  // excesses (the table check above keeps every width within kMaxWidth). The
  // excesses' sum is Σ_s 2^s · popcount(row & M_s), M_s the row's bits of
  // weight 2^s (bias bits in none): a few popcounts a block, not a field a
  // column.
  // One pass over the columns: the floors', the width fields' and the first
  // row's bits, and the masks, each at a stride of kMaxWords words (on the
  // stack: at most kMaxDofs columns of kMaxWidthBits + 1 bits), each word
  // zeroed when the fields first reach it (the whole array is 2.5 KB, a fixed
  // cost every decode if zeroed whole).
  constexpr std::size_t kMaxWords = (kMaxDofs * (kMaxWidthBits + 1) + 63) / 64;
  std::array<std::uint64_t, kMaxWidthBits * kMaxWords> weight_mask;
  std::uint32_t floor_bits = 0, wbits = 0, base_bits = 0;
  std::size_t zeroed = 0; // words zeroed in every stripe
  const auto zero_to = [&](std::size_t words) {
    for (; zeroed < words; ++zeroed)
      for (int s = 0; s < kMaxWidthBits; ++s)
        weight_mask[s * kMaxWords + zeroed] = 0;
  };
  for (const Column &col : h.column) {
    floor_bits += col.width_floor;
    base_bits += col.base_width;
    wbits += col.bias_bit();
    const std::uint32_t e = col.excess_bits(); // ≤ kMaxWidthBits, checked
    zero_to((std::size_t{wbits} + e + 63) / 64);
    for (std::uint32_t s = 0; s < e; ++s)
      weight_mask[s * kMaxWords + (wbits + s) / 64] |= std::uint64_t{1}
                                                       << ((wbits + s) % 64);
    wbits += e;
  }
  const std::size_t words = (std::size_t{wbits} + 63) / 64;
  zero_to(words);
  const std::uint32_t width_bytes = (wbits + 7) / 8,
                      base_bytes = (base_bits + 7) / 8;
  const WeightedBits excess_sum = weighted_bits_here();
  std::uint64_t at = 0;
  for (std::uint32_t b = 0; b < h.blocks; ++b) {
    if (h.block_at[b] != at)
      r.fail_at(
          offsets_at + 4 * std::size_t{b},
          fmt::format("block {}: offset {} but the blocks before it end at {}",
                      b, h.block_at[b], at));
    // field() reads a u32 from the row's bytes: at most 3 past the payload's
    // end, into the trailer.
    if (at + width_bytes > h.payload_bytes)
      r.fail_at(h.payload_at + at,
                fmt::format("block {}: widths run past the payload", b));
    // Whole 8-byte loads wherever the stream has the bytes (the masks are 0
    // past the row's fields); the byte loop only at the stream's end.
    const std::size_t readable = bytes.size() - (h.payload_at + at);
    const std::uint32_t bits =
        floor_bits + excess_sum(payload + at,
                                std::min<std::size_t>(readable, 8 * words),
                                weight_mask.data(), words, kMaxWords);
    at += width_bytes + base_bytes +
          std::uint64_t{h.rows(b) - 1} * ((bits + 7) / 8);
    if (at > h.payload_bytes)
      r.fail_at(offsets_at + 4 * std::size_t{b},
                fmt::format("block {} runs past the payload", b));
  }
  if (at != h.payload_bytes)
    r.fail_at(h.payload_at + at, "block sizes do not add up to the payload");
  return h;
}

} // namespace bap::bounded_pack::impl
