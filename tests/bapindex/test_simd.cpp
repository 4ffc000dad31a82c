// The SIMD decoder loops against the scalar reference: bit-identical X̂ on real clips, every b,
// both index layouts, open and closed loop, every path this CPU runs; and their error checks.
#include <catch2/catch.hpp>

#include <cstring>

#include "bapindex_helpers.h"
#include "codecs/bapindex/impl/decode_kernels.h"
#include "base/checksum.h"
#include "base/error.h"

using namespace bap;
using namespace bap::bapindex;
using namespace bap::test;

namespace {

std::vector<DecoderPath> simd_paths() {
  std::vector<DecoderPath> v;
  for (DecoderPath p : {DecoderPath::avx2, DecoderPath::avx512, DecoderPath::neon})
    if (decoder_path_supported(p)) v.push_back(p);
  return v;
}

// Checks every SIMD path against scalar for one stream; the scalar output is also checked against
// the encoder's own reconstruction rule at one value, so a broken reference cannot pass silently.
void check_paths(const Motion& mo, const Params& p) {
  const Encoded e = encode(mo, p);
  const MotionMatrix ref = decode_with(e, mo, DecoderPath::scalar);
  // With and without the checksum: the AVX-512 loop that hashes beside the rows is another loop.
  for (DecoderPath path : simd_paths())
    for (bool verify : {true, false}) {
      INFO("decoder " << decoder_path_name(path) << " verify " << verify << " " << p.describe());
      CHECK(same_bits(decode_with(e, mo, path, verify), ref));
    }
  CHECK(same_bits(decode_with(e, mo, DecoderPath::automatic), ref));
}

}  // namespace

TEST_CASE("this machine runs at least one SIMD decoder (CI machines have AVX-512 VBMI)", "[bapindex][simd]") {
  // Not an assertion about every CPU: it names what the rest of this file covers here.
  WARN("decoder paths: auto = " << decoder_path_name(resolve_decoder_path(DecoderPath::automatic)));
  CHECK(resolve_decoder_path(DecoderPath::scalar) == DecoderPath::scalar);
  if (!impl::cpu_has_avx512vbmi())
    CHECK_THROWS_AS(resolve_decoder_path(DecoderPath::avx512), UsageError);
}

TEST_CASE("SIMD decoders are bit-identical to scalar on every default clip, b 3..8, both layouts, open and closed loop",
          "[bapindex][simd]") {
  for (const auto& name : test::default_clips()) {
    if (name == "131_01") continue;  // BVH twin, read by the motion tests
    const Motion& mo = test::clip(name);
    for (int bits = 3; bits <= 8; ++bits)
      for (bool pack : {false, true})
        for (bool closed : {false, true}) {
          Params p;
          p.bits = bits;
          p.pack = pack;
          p.closed_loop = closed;
          p.fdf = (bits * 5) % 13;  // 0..12, a different float/index split per b
          p.nd = bits % 2 ? 0 : 37;   // one segment, or many with a short last one
          INFO(name);
          check_paths(mo, p);
        }
  }
}

TEST_CASE("SIMD decoders are bit-identical to scalar for b 1, 2 and 9..16 (u16 and packed)", "[bapindex][simd]") {
  const Motion& mo = test::clip("02_03");
  for (int bits : {1, 2, 9, 11, 16})
    for (bool pack : {false, true}) {
      Params p;
      p.bits = bits;
      p.pack = pack;
      p.fdf = 5;
      p.nd = 50;
      check_paths(mo, p);
    }
}

TEST_CASE("SIMD decoders are bit-identical to scalar for segments shorter than the AVX-512 loop's pipeline",
          "[bapindex][simd]") {
  // The AVX-512 loop loads a row's indices up to four rows before it decodes it, so segments of
  // 1..4 rows exercise loads past a segment's last row (which must read nothing) and the hash
  // carried across many tiny segments.
  const Motion& mo = test::clip("02_01");
  for (std::size_t nd : {1, 2, 3, 4, 5})
    for (int bits : {5, 8})
      for (bool pack : {false, true}) {
        Params p;
        p.nd = static_cast<int>(nd);
        p.bits = bits;
        p.pack = pack;
        p.fdf = bits == 5 ? 3 : 0;
        check_paths(mo, p);
      }
}

TEST_CASE("SIMD decoders handle rows wider than 64 indexed columns and every FDF up to m", "[bapindex][simd]") {
  // 150 columns: three 64-column blocks, the last one partial; the real clips have m = 62.
  std::vector<std::vector<float>> rows(90, std::vector<float>(150));
  std::vector<int> levels(150);
  for (std::size_t c = 0; c < 150; ++c) levels[c] = 1 + static_cast<int>(c % 6);
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t c = 0; c < 150; ++c)
      rows[i][c] = static_cast<float>(std::sin(0.05 * double(i) * double(1 + c % 7)) * double(10 + c));
  const Motion mo = test::synthetic(rows, levels);
  for (int fdf : {0, 1, 17, 86, 149, 150})
    for (int bits : {4, 7, 8})
      for (bool pack : {false, true}) {
        Params p;
        p.fdf = fdf;
        p.bits = bits;
        p.pack = pack;
        p.nd = 31;
        check_paths(mo, p);
      }
  const Motion& jog = test::clip("02_03");
  for (int fdf = 0; fdf <= 62; ++fdf) {
    Params p;
    p.fdf = fdf;
    check_paths(jog, p);
  }
}

TEST_CASE("every decoder reports an index outside the table, at its byte", "[bapindex][simd]") {
  const Motion& mo = test::clip("02_03");
  Params p;
  p.bits = 5;
  p.nd = 60;
  Encoded e = encode(mo, p);
  // The first index of the second row of the first segment: header, I, c1, table, then row 1.
  const std::size_t at = kHeaderFixedBytes + 4 * 62 + 4 + 4 * 32 + 62;
  e.bytes[at] = std::byte{40};
  const std::uint32_t sum = container_checksum(std::span(e.bytes).first(e.bytes.size() - 4));
  std::memcpy(e.bytes.data() + e.bytes.size() - 4, &sum, 4);
  std::vector<DecoderPath> paths = simd_paths();
  paths.push_back(DecoderPath::scalar);
  for (DecoderPath path : paths) {
    MotionMatrix X(mo.frames(), mo.dofs());
    DecodeOptions o;
    o.path = path;
    INFO(decoder_path_name(path));
    try {
      decode(e.bytes, X, "bad.bai", o);
      FAIL("no error");
    } catch (const InputError& err) {
      CHECK(err.position() == at);
      CHECK(std::string(err.what()).find("index 40 is outside") != std::string::npos);
    }
  }
}

TEST_CASE("the checksum is verified unless verify is off — version 1 streams (XXH32) still decode",
          "[bapindex][simd]") {
  const Motion& mo = test::clip("02_03");
  Params p;
  p.fdf = 6;
  Encoded e = encode(mo, p);
  const MotionMatrix ref = test::decode_X(e, 173, 62);
  // The trailer is XXH3-64's low half of everything before it, computed here by libxxhash directly.
  std::uint32_t stored;
  std::memcpy(&stored, e.bytes.data() + e.bytes.size() - 4, 4);
  CHECK(stored == checksum_xxh3_32(std::span(e.bytes).first(e.bytes.size() - 4)));
  CHECK(stored != checksum32(std::span(e.bytes).first(e.bytes.size() - 4)));

  std::vector<std::byte> bad = e.bytes;
  bad[kHeaderFixedBytes + 4 * 62 + 4 + 100] ^= std::byte{1};  // a table byte
  MotionMatrix X(173, 62);
  CHECK_THROWS_WITH(decode(bad, X, "bad.bai"), Catch::Contains("checksum mismatch"));
  DecodeOptions unverified;
  unverified.verify = false;
  CHECK_NOTHROW(decode(bad, X, "bad.bai", unverified));
  CHECK(!same_bits(X, ref));

  std::vector<std::byte> v1 = e.bytes;
  const std::uint16_t one = 1;
  std::memcpy(v1.data() + 4, &one, 2);
  const std::uint32_t xxh32 = checksum32(std::span(v1).first(v1.size() - 4));
  std::memcpy(v1.data() + v1.size() - 4, &xxh32, 4);
  MotionMatrix Y(173, 62);
  decode(v1, Y, "v1.bai");
  CHECK(same_bits(Y, ref));
}

TEST_CASE("every decoder verifies the checksum while decoding: corruption anywhere is a checksum mismatch, not what it "
          "breaks", "[bapindex][simd]") {
  const Motion& mo = test::clip("02_01");
  std::vector<DecoderPath> paths = simd_paths();
  paths.push_back(DecoderPath::scalar);
  struct Shape {
    int bits, fdf;
    std::size_t nd;
    bool pack;
  };
  // One segment, many (the hash paced across them), float columns (more stream than rows), all
  // floats (no index column), packed.
  for (const Shape sh : {Shape{8, 0, 0, false}, Shape{5, 0, 37, false}, Shape{8, 12, 50, false}, Shape{8, 62, 0, false},
                         Shape{4, 3, 0, true}}) {
    Params p;
    p.bits = sh.bits;
    p.fdf = sh.fdf;
    p.nd = sh.nd;
    p.pack = sh.pack;
    const Encoded e = encode(mo, p);
    const std::size_t first_segment = kHeaderFixedBytes + 4 * 62;
    // The first segment's c1 word (a "segment word" error otherwise), a table byte, a byte in the
    // middle and the last byte before the trailer.
    for (std::size_t at : {first_segment, first_segment + 4 + 9, e.bytes.size() / 2, e.bytes.size() - 5}) {
      std::vector<std::byte> bad = e.bytes;
      bad[at] ^= std::byte{0x40};
      for (DecoderPath path : paths) {
        MotionMatrix X(mo.frames(), mo.dofs());
        DecodeOptions o;
        o.path = path;
        INFO(decoder_path_name(path) << " " << p.describe() << " byte " << at);
        CHECK_THROWS_WITH(decode(bad, X, "bad.bai", o), Catch::Contains("checksum mismatch"));
      }
    }
    for (DecoderPath path : paths) {
      INFO(decoder_path_name(path) << " " << p.describe());
      MotionMatrix X(mo.frames(), mo.dofs());
      DecodeOptions o;
      o.path = path;
      CHECK_NOTHROW(decode(e.bytes, X, "good.bai", o));
    }
  }
}
