#pragma once
// The decoder's per-segment loops, one per instruction set (scalar reference, AVX2, AVX-512 VBMI on
// x86-64; NEON on aarch64), chosen at run time. Every path does the same float additions in the same order, so X̂ is
// bit-identical whichever runs (tests/bapindex/test_simd.cpp).
#include <cstddef>
#include <cstdint>

#include "codecs/bapindex/bapindex.h"
#include "base/bytes.h"
#include "codecs/common/xxh3_stripes.h"

namespace bap::bapindex::impl {

enum class Layout { u8, u16, packed };

// The j-th index of a segment (unmasked for u8/u16, masked by construction when packed).
template <Layout L>
inline std::uint32_t index_at(const std::byte* base, std::size_t j, int bits, std::uint32_t mask) {
  if constexpr (L == Layout::u8) {
    (void)bits, (void)mask;
    return static_cast<std::uint32_t>(base[j]);
  } else if constexpr (L == Layout::u16) {
    (void)bits, (void)mask;
    return load_le<std::uint16_t>(base + 2 * j);
  } else {
    // LSB-first bit stream: shift and mask. At least 3 bytes (the trailer) follow any index byte,
    // so the 4-byte load stays inside the file.
    const std::size_t bit = j * static_cast<std::size_t>(bits);
    return (load_le<std::uint32_t>(base + (bit >> 3)) >> (bit & 7)) & mask;
  }
}

struct SegmentArgs {
  const std::byte* table;     // 2^b float32, unaligned
  const std::byte* floats;    // rows × fdf float32: X itself for the float columns
  const std::byte* indices;   // the segment's indices in `layout`
  const std::byte* file_end;  // one past the file's last byte: no load reaches it
  std::size_t rows, m, fdf;
  int bits;
  Layout layout;
  float* out;          // rows × m: X̂ rows of the segment
  const float* prev;   // the X̂ row before the segment
  // The stream's checksum, run alongside the rows by loops that can (AVX-512), paced by the rows of
  // the later segments (hash_rows_after); the last segment (hash_finish) runs all that is left but
  // XXH3's last stripe. Null when not verifying; loops that leave it leave it to Xxh3Stripes::digest().
  Xxh3Stripes* hash = nullptr;
  std::size_t hash_rows_after = 0;
  bool hash_finish = false;
};

// X̂ rows of one segment. Returns the OR of every unmasked index (u8/u16 layouts) so that one
// check after the loop finds an index ≥ 2^b; lookups mask, so a bad index never reads outside
// the table. Packed indices are masked by construction: 0.
using SegmentKernel = std::uint32_t (*)(const SegmentArgs&);

std::uint32_t decode_segment_scalar(const SegmentArgs& a);
std::uint32_t decode_segment_avx2(const SegmentArgs& a);
std::uint32_t decode_segment_avx512(const SegmentArgs& a);  // falls back to AVX2 for b > 8
std::uint32_t decode_segment_neon(const SegmentArgs& a);    // aarch64 builds only (decode_neon.cpp)
// Whether k is the AVX-512 loop (false on builds without it), so callers name no x86 symbol.
bool is_avx512_kernel(SegmentKernel k);

// Whether some of the 2^b table entries is NaN or infinite, 16 entries a vector (the decoder's
// table check where the CPU has AVX-512: the portable loop it replaces vectorises to SSE2 only,
// 4 entries a step, and runs on every segment of every decode).
bool table_has_nonfinite_avx512(const std::byte* table, int bits);

bool cpu_has_avx2();
bool cpu_has_avx512vbmi();  // AVX-512 F, BW, VL and VBMI, and the OS saves the zmm state
bool cpu_has_neon();        // an aarch64 build (Advanced SIMD is part of the base architecture)
const char* decoder_path_needs(DecoderPath p);  // what a path needs, for the error that refuses it

// The path `auto` picks on this CPU; the kernel of a path (UsageError when the CPU lacks it).
DecoderPath best_decoder_path();
SegmentKernel kernel_for(DecoderPath p);

}  // namespace bap::bapindex::impl
