// The NEON decoder loop against the scalar reference: bit-identical X̂ on every default clip, both
// index layouts, b through the byte planes' one, two and four TBL chunks and the u16 lanes.
// Built only for aarch64 targets (tests/CMakeLists.txt leaves *neon* test files out of other builds,
// and says so when configuring); in build-arm64 it runs under qemu.
#include <catch2/catch.hpp>

#include <cstring>

#include "bapindex_helpers.h"
#include "codecs/bapindex/impl/decode_kernels.h"
#include "codecs/bapindex/size_model.h"
#include "base/checksum.h"
#include "base/error.h"

using namespace bap;
using namespace bap::bapindex;
using namespace bap::test;

TEST_CASE("an aarch64 build decodes with NEON, and auto picks it", "[bapindex][simd][neon]") {
  CHECK(impl::cpu_has_neon());
  CHECK(decoder_path_supported(DecoderPath::neon));
  CHECK(resolve_decoder_path(DecoderPath::automatic) == DecoderPath::neon);
  CHECK(parse_decoder_path("neon") == DecoderPath::neon);
  CHECK(std::string(decoder_path_name(DecoderPath::neon)) == "neon");
  // No x86 loop in this build: asking for one is a usage error, not a crash.
  CHECK_THROWS_AS(resolve_decoder_path(DecoderPath::avx2), UsageError);
  CHECK_THROWS_AS(resolve_decoder_path(DecoderPath::avx512), UsageError);
}

TEST_CASE("NEON decoding is bit-identical to scalar on every default clip", "[bapindex][simd][neon]") {
  int compared = 0;
  for (const auto& name : test::default_clips()) {
    const Motion& mo = test::clip(name);
    // b 4 and 6: one TBL chunk; 7: a TBL and a TBX; 8: four chunks; 11: the u16 layout's lanes.
    for (int bits : {4, 6, 7, 8, 11})
      for (bool pack : {false, true}) {
        Params p;
        p.bits = bits;
        p.pack = pack;
        p.closed_loop = bits % 2 == 0;
        p.fdf = (bits * 5) % 13;  // a different float/index split per b (some rows end in a tail)
        p.nd = bits % 3 ? 37 : 0;  // many segments with a short last one, or one
        const Encoded e = encode(mo, p);
        const MotionMatrix ref = decode_with(e, mo, DecoderPath::scalar);
        INFO(name << " " << p.describe());
        CHECK(same_bits(decode_with(e, mo, DecoderPath::neon), ref));
        CHECK(same_bits(decode_with(e, mo, DecoderPath::neon, false), ref));
        CHECK(same_bits(decode_with(e, mo, DecoderPath::automatic), ref));
        ++compared;
      }
  }
  CHECK(compared == 70);
}

TEST_CASE("the NEON loop reports an index outside the table at its byte, in a vector and in a row's tail",
          "[bapindex][simd][neon]") {
  const Motion& mo = test::clip("02_03");
  Params p;
  p.bits = 5;  // the byte layout: three spare bits per index
  p.nd = 60;
  const Encoded good = encode(mo, p);
  // Row 1 of the first segment (header, I, c1, table, then row 0's 62 indices): column 0 is in the
  // first 16-index vector, column 61 in the 14-index tail after three vectors.
  const std::size_t row1 = kHeaderFixedBytes + 4 * 62 + 4 + 4 * 32 + 62;
  for (std::size_t col : {std::size_t{0}, std::size_t{61}}) {
    std::vector<std::byte> b = good.bytes;
    b[row1 + col] = std::byte{40};
    const std::uint32_t sum = container_checksum(std::span(b).first(b.size() - 4));
    std::memcpy(b.data() + b.size() - 4, &sum, 4);
    for (DecoderPath path : {DecoderPath::neon, DecoderPath::scalar}) {
      INFO(decoder_path_name(path) << " column " << col);
      MotionMatrix X(mo.frames(), mo.dofs());
      DecodeOptions o;
      o.path = path;
      try {
        decode(b, X, "bad.bai", o);
        FAIL("no error");
      } catch (const InputError& err) {
        CHECK(err.position() == row1 + col);
        CHECK_THAT(std::string(err.what()), Catch::Contains("index 40 is outside"));
      }
    }
  }
}
