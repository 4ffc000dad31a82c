// The decoder's table check (a NaN or infinite entry is refused, naming the entry) on every decoder
// path, and its AVX-512 form against std::isfinite entry by entry.
#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "bapindex_helpers.h"
#include "codecs/bapindex/impl/decode_kernels.h"
#include "base/arch.h"
#include "base/checksum.h"
#include "base/error.h"

using namespace bap;
using namespace bap::bapindex;

namespace {

// Bit patterns at and around the edge of the finite floats, both signs.
constexpr std::uint32_t kFinite[] = {0x00000000u, 0x80000000u, 0x00000001u, 0x807fffffu,
                                     0x3f800000u, 0x7f7fffffu, 0xff7fffffu, 0x00800000u};
constexpr std::uint32_t kNonFinite[] = {0x7f800000u, 0xff800000u, 0x7fc00000u, 0xffc00001u, 0x7f800001u, 0xffffffffu};

[[maybe_unused]] std::vector<std::byte> table_of(std::size_t entries, std::uint32_t fill) {
  std::vector<std::byte> t(4 * entries);
  for (std::size_t e = 0; e < entries; ++e) std::memcpy(t.data() + 4 * e, &fill, 4);
  return t;
}

[[maybe_unused]] bool has_nonfinite(const std::vector<std::byte>& t) {
  for (std::size_t e = 0; e < t.size() / 4; ++e) {
    float v;
    std::memcpy(&v, t.data() + 4 * e, 4);
    if (!std::isfinite(v)) return true;
  }
  return false;
}

}  // namespace

#if BAP_ARCH_X86_64  // the AVX-512 check exists in x86-64 builds only
TEST_CASE("the AVX-512 table check finds a NaN or infinity at every entry, for every b, and nothing else",
          "[bapindex][simd]") {
  if (!decoder_path_supported(DecoderPath::avx512)) {
    CHECK_FALSE(impl::cpu_has_avx512vbmi());
    return;  // the check runs only beside the AVX-512 loop
  }
  for (int bits = 1; bits <= 16; ++bits) {
    const std::size_t entries = std::size_t{1} << bits;
    INFO("b = " << bits);
    for (std::uint32_t fill : kFinite) {
      const std::vector<std::byte> t = table_of(entries, fill);
      REQUIRE_FALSE(has_nonfinite(t));
      CHECK_FALSE(impl::table_has_nonfinite_avx512(t.data(), bits));
    }
    // Every position up to 64 entries (each lane of the first vectors and a partial one for b < 4),
    // then a spread of them.
    for (std::size_t at = 0; at < entries; at = at < 64 ? at + 1 : at * 3 + 1) {
      for (std::uint32_t bad : kNonFinite) {
        std::vector<std::byte> t = table_of(entries, 0x3f800000u);
        std::memcpy(t.data() + 4 * at, &bad, 4);
        INFO("entry " << at << " = 0x" << std::hex << bad);
        REQUIRE(has_nonfinite(t));
        CHECK(impl::table_has_nonfinite_avx512(t.data(), bits));
      }
    }
    // The last entry too (the spread above may skip it).
    std::vector<std::byte> t = table_of(entries, 0xbf000000u);
    std::memcpy(t.data() + 4 * (entries - 1), &kNonFinite[0], 4);
    CHECK(impl::table_has_nonfinite_avx512(t.data(), bits));
  }
}
#endif

TEST_CASE("every decoder refuses a non-finite table entry, naming it", "[bapindex][simd][bad]") {
  const Motion& mo = test::clip("02_03");
  for (int bits : {2, 8, 11}) {
    Params p;
    p.fdf = 6;
    p.bits = bits;
    p.nd = 60;
    const Encoded e = encode(mo, p);
    const std::size_t entries = std::size_t{1} << bits;
    // Second segment's table: after the first segment (its word, table, float columns and indices).
    const std::size_t seg0 = kHeaderFixedBytes + 4 * 62;
    const std::size_t seg1 = seg0 + kSegmentOverheadBytes + 4 * entries + 60 * 6 * 4 + 60 * 56 * (bits <= 8 ? 1 : 2);
    const std::size_t table1 = seg1 + kSegmentOverheadBytes;
    for (std::size_t entry : {std::size_t{0}, entries / 2 + 1, entries - 1}) {
      std::vector<std::byte> b = e.bytes;
      const float inf = -std::numeric_limits<float>::infinity();
      std::memcpy(b.data() + table1 + 4 * entry, &inf, 4);
      const std::uint32_t c = container_checksum(std::span(b).first(b.size() - 4));
      std::memcpy(b.data() + b.size() - 4, &c, 4);
      for (DecoderPath path : {DecoderPath::scalar, DecoderPath::avx2, DecoderPath::avx512}) {
        if (!decoder_path_supported(path)) continue;
        INFO("b = " << bits << ", entry " << entry << ", " << decoder_path_name(path));
        MotionMatrix X(mo.frames(), mo.dofs());
        DecodeOptions o;
        o.path = path;
        try {
          decode(b, X, "table.bai", o);
          FAIL("decoded");
        } catch (const InputError& err) {
          CHECK_THAT(err.what(), Catch::Contains(fmt::format("table entry {} is not a finite number", entry)));
          CHECK(err.where() == InputError::Where::byte);
          CHECK(err.position() == table1 + 4 * entry);
        }
      }
    }
  }
}
