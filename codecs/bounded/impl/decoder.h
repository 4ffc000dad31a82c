#pragma once
// Pieces the scalar and the SIMD symbol decoders share.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/error.h"

namespace bap::bounded::impl {

// The raw varint stream of a segment, bounds-checked.
struct Raw {
  const std::byte* p;
  const std::byte* end;
  std::size_t base;  // file offset of the raw stream's first byte
  const std::byte* begin;
  const std::string* file;
  std::uint32_t varint() {
    std::uint32_t v = 0;
    for (int shift = 0; shift < 35; shift += 7) {
      if (p == end) throw InputError::at_byte(*file, base + static_cast<std::size_t>(p - begin), "raw stream ends inside a value");
      const auto b = static_cast<std::uint8_t>(*p++);
      v |= static_cast<std::uint32_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    throw InputError::at_byte(*file, base + static_cast<std::size_t>(p - begin), "varint longer than 5 bytes");
  }
};

// Per-column parameters as lane loads read them: m + kLanes entries, entry j = column j mod m.
struct LaneColumns {
  std::vector<std::int32_t> table;   // offset of the model's table from models()[0].table, in u32
  std::vector<std::int32_t> shift;   // kProbBits − low bits
  std::vector<std::int32_t> escape;  // the model's escape symbol
};

bool have_avx2();    // false on builds other than x86-64
bool have_avx512();  // AVX-512 F, BW and VL; false on builds other than x86-64
bool have_neon();    // an aarch64 build
// Decodes whole groups of kLanes symbols from symbol i (a multiple of kLanes; c = i mod m) while 64
// bytes of words remain; returns the symbol it stopped at, with x, w and c advanced. Output identical to the
// scalar loop's.
std::size_t decode_groups_avx2(std::uint32_t* x, const std::byte*& w, const std::byte* end, std::size_t i,
                               std::size_t count, std::uint32_t& c, std::uint32_t m, const LaneColumns& lc,
                               std::uint32_t* z, Raw& raw);
// The same, 16 lanes in one zmm register; identical output again.
std::size_t decode_groups_avx512(std::uint32_t* x, const std::byte*& w, const std::byte* end, std::size_t i,
                                 std::size_t count, std::uint32_t& c, std::uint32_t m, const LaneColumns& lc,
                                 std::uint32_t* z, Raw& raw);
// The same, four registers of four lanes (aarch64 builds only: rans_neon.cpp); identical output again.
std::size_t decode_groups_neon(std::uint32_t* x, const std::byte*& w, const std::byte* end, std::size_t i,
                               std::size_t count, std::uint32_t& c, std::uint32_t m, const LaneColumns& lc,
                               std::uint32_t* z, Raw& raw);

}  // namespace bap::bounded::impl
