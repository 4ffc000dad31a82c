// Bad input: corrupt, truncated, bad checksum, absurd header, a symbol stream past its end, bad
// options and bad motions. Each gets a clear error, never a crash or an out-of-bounds read.
#include <catch2/catch.hpp>

#include <limits>
#include <random>

#include "codecs/codec.h"
#include "mpeg4/mpeg4_test_util.h"

using namespace bap;
using namespace bap::test;

namespace bap {
CodecEntry mpeg4_codec_entry();
CodecEntry mpeg4_fast_codec_entry();
}  // namespace bap

namespace {
const std::string kFile = "bad.m4b";

std::vector<std::byte> encoded(mpeg4::Backend backend, int iframe = 0) {
  mpeg4::Params p;
  p.backend = backend;
  p.iframe_interval = iframe;
  return mpeg4::encode(clip("05_02"), p).bytes;
}

void decode_bytes(const std::vector<std::byte>& bytes) {
  const StreamInfo info = mpeg4::stream_info(bytes, kFile);
  MotionMatrix X(info.frames, info.dofs);
  mpeg4::decode(bytes, X, kFile);
}

std::string error_of(const std::vector<std::byte>& bytes) {
  try {
    decode_bytes(bytes);
  } catch (const InputError& e) {
    REQUIRE(e.file() == kFile);
    return e.reason();
  }
  FAIL("no InputError");
  return {};
}
}  // namespace

TEST_CASE("mpeg4 rejects truncated streams at every length", "[mpeg4][bad-input]") {
  for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
    const auto good = encoded(backend);
    for (std::size_t len = 0; len < good.size(); len += (len < 128 ? 1 : 97)) {
      std::vector<std::byte> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(len));
      REQUIRE_THROWS_AS(decode_bytes(cut), InputError);
    }
  }
}

TEST_CASE("mpeg4 rejects corrupt bytes and a bad checksum", "[mpeg4][bad-input]") {
  const auto good = encoded(mpeg4::Backend::fba);
  std::mt19937 rng(4);
  for (int trial = 0; trial < 64; ++trial) {
    auto bad = good;
    const std::size_t at = rng() % bad.size();
    bad[at] ^= static_cast<std::byte>(1 + rng() % 255);
    REQUIRE_THROWS_AS(decode_bytes(bad), InputError);
  }
  auto bad_sum = good;
  bad_sum.back() ^= std::byte{0x80};
  REQUIRE_THAT(error_of(bad_sum), Catch::Contains("checksum"));
  auto bad_magic = good;
  bad_magic[0] = std::byte{'X'};
  REQUIRE_THAT(error_of(bad_magic), Catch::Contains("magic"));
  auto trailing = good;
  trailing.push_back(std::byte{0});
  REQUIRE_THROWS_AS(decode_bytes(trailing), InputError);
}

TEST_CASE("mpeg4 rejects absurd headers before allocating", "[mpeg4][bad-input]") {
  const auto good = encoded(mpeg4::Backend::fba);
  auto forged = [&](std::size_t at, auto value) {
    auto b = good;
    poke(b, at, value);
    reseal(b);
    return b;
  };
  REQUIRE_THAT(error_of(forged(8, std::uint32_t{0xFFFFFFFFu})), Catch::Contains("absurd frame count"));
  REQUIRE_THAT(error_of(forged(8, std::uint32_t{0})), Catch::Contains("absurd frame count"));
  REQUIRE_THAT(error_of(forged(12, std::uint32_t{1u << 30})), Catch::Contains("absurd dof count"));
  REQUIRE_THAT(error_of(forged(16, std::numeric_limits<double>::quiet_NaN())), Catch::Contains("absurd fps"));
  REQUIRE_THAT(error_of(forged(40, -1.0)), Catch::Contains("absurd unit"));
  REQUIRE_THAT(error_of(forged(52, std::uint32_t{7})), Catch::Contains("segments"));
  REQUIRE_THAT(error_of(forged(56, std::uint32_t{0xFFFFFF00u})), Catch::Contains("header describes"));
  const std::size_t m = 62;
  REQUIRE_THAT(error_of(forged(60 + 1, std::uint32_t{0})), Catch::Contains("absurd step"));
  REQUIRE_THAT(error_of(forged(60 + 5 * m + 4, std::uint16_t{60000})), Catch::Contains("alphabet"));
  REQUIRE_THAT(error_of(forged(60 + 5 * m, std::int32_t{1 << 30})), Catch::Contains("range minimum"));
  REQUIRE_THAT(error_of(forged(60 + 11 * m, std::uint32_t{5})), Catch::Contains("segment 0"));
  // More P-frames than flush bits could fit: the frame count is checked against the payload.
  auto many = good;
  const std::uint32_t payload = peek<std::uint32_t>(good, 56);
  const std::uint32_t frames = payload * 4 + 10;
  if (std::uint64_t{frames} * m <= (1u << 27)) {
    poke(many, 8, frames);
    reseal(many);
    REQUIRE_THAT(error_of(many), Catch::Contains("cannot fit"));
  }
}

TEST_CASE("mpeg4 rejects frame counts the payload cannot hold, for either coder", "[mpeg4][bad-input]") {
  const Motion m = synthetic_like(clip("05_02"), 3);
  for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
    mpeg4::Params p;
    p.backend = backend;
    auto b = mpeg4::encode(m, p).bytes;
    REQUIRE(peek<std::uint32_t>(b, 56) < 1000);
    poke(b, 8, std::uint32_t{2000000});  // 2M × 62 values: within the absolute limits
    reseal(b);
    try {
      mpeg4::stream_info(b, kFile);
      FAIL("probe accepted the forged frame count");
    } catch (const InputError& e) {
      REQUIRE_THAT(e.reason(), Catch::Contains("cannot fit"));
    }
  }
}

TEST_CASE("mpeg4 rejects a symbol stream that runs past its end", "[mpeg4][bad-input]") {
  for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
    const auto good = encoded(backend);
    const std::size_t m = 62;
    const std::uint32_t payload = peek<std::uint32_t>(good, 56);
    for (std::uint32_t drop : {1u, 2u, 5u, payload / 2}) {
      // A consistent, checksummed container whose payload simply ends too early.
      std::vector<std::byte> b(good.begin(), good.end());
      const std::size_t end = payload_offset(m, 1) + payload;
      b.erase(b.begin() + static_cast<std::ptrdiff_t>(end - drop), b.begin() + static_cast<std::ptrdiff_t>(end));
      poke(b, 56, payload - drop);
      reseal(b);
      INFO("backend " << static_cast<int>(backend) << " drop " << drop);
      REQUIRE_THAT(error_of(b), Catch::Contains("runs past its end") || Catch::Contains("cannot fit"));
    }
  }
}

TEST_CASE("mpeg4 rejects segments whose offsets or contents disagree", "[mpeg4][bad-input]") {
  const auto good = encoded(mpeg4::Backend::fba, 40);
  const std::size_t m = 62;
  const std::uint32_t frames = peek<std::uint32_t>(good, 8);
  const std::size_t segments = (frames + 39) / 40;
  REQUIRE(peek<std::uint32_t>(good, 52) == segments);
  auto b = good;
  const std::size_t off1 = 60 + 11 * m + 4;
  poke(b, off1, peek<std::uint32_t>(good, off1) + 3);  // segment 1 starts 3 bytes late
  reseal(b);
  REQUIRE_THROWS_AS(decode_bytes(b), InputError);
  auto c = good;
  poke(c, off1, peek<std::uint32_t>(good, off1 + 4) + 1);  // out of order
  reseal(c);
  REQUIRE_THAT(error_of(c), Catch::Contains("out of order"));
}

TEST_CASE("mpeg4 decode checks the output size — options are validated", "[mpeg4][bad-input]") {
  const auto good = encoded(mpeg4::Backend::fba);
  MotionMatrix wrong(3, 62);
  REQUIRE_THROWS_AS(mpeg4::decode(good, wrong, kFile), UsageError);
  const CodecEntry e = mpeg4_codec_entry();
  REQUIRE_THROWS_AS(e.create({{"fdf", "6"}}), UsageError);
  REQUIRE_THROWS_AS(e.create({{"step", "0"}}), UsageError);
  REQUIRE_THROWS_AS(e.create({{"step", "16x"}}), UsageError);
  REQUIRE_THROWS_AS(e.create({{"step", "70000"}}), UsageError);
  REQUIRE_THROWS_AS(e.create({{"iframe", "-1"}}), UsageError);
  REQUIRE_THROWS_AS(e.create({{"bqp", "32"}}), UsageError);
  REQUIRE_THROWS_AS(e.create({{"bqp", "4:0"}}), UsageError);
  REQUIRE_THROWS_AS(e.create({{"translation-unit", "0"}}), UsageError);
  REQUIRE_THROWS_AS(e.create({{"translation-unit", "abc"}}), UsageError);
  REQUIRE(e.create({{"step", "8"}, {"iframe", "30"}})->describe().find("step=8 iframe=30") != std::string::npos);
  REQUIRE(e.create({{"bqp", "4:3"}})->describe().find("bqp=4 scale_index=3") != std::string::npos);
  REQUIRE(mpeg4_fast_codec_entry().create({{"translation-unit", "1e-4"}})->name() == "mpeg4-fast");
  // A per-column index list of the wrong length is caught at encode time.
  auto c = e.create({{"bqp", "4:1,2,3"}});
  REQUIRE_THROWS_AS(c->encode(clip("05_02")), UsageError);
}

TEST_CASE("mpeg4 rejects non-finite and out-of-range input values, naming the motion", "[mpeg4][bad-input]") {
  Motion m = synthetic_like(clip("05_02"), 20);
  m.source = "nan.amc";
  m.X(7, 10) = std::numeric_limits<float>::quiet_NaN();
  try {
    mpeg4::encode(m, {});
    FAIL("no error");
  } catch (const InputError& e) {
    REQUIRE(e.file() == "nan.amc");
    REQUIRE_THAT(e.reason(), Catch::Contains("not a finite number"));
  }
  m.X(7, 10) = 1e9f;
  REQUIRE_THROWS_AS(mpeg4::encode(m, {}), InputError);
  Motion empty = m;
  empty.X.resize(0, m.dofs());
  REQUIRE_THROWS_AS(mpeg4::encode(empty, {}), InputError);
}

// Hand-made edge streams (tests/fuzz/corpus/mpeg4/hand-*.m4b, written field by field from FORMAT.md,
// payloads from the FBA coder alone): the fuzzer starts from them; each decodes, and altered padding
// is rejected.
TEST_CASE("mpeg4 hand-made edge streams: padding with a stuffed 1, no payload, escapes — altered padding rejected",
          "[mpeg4][bad-input]") {
  const auto dir = bap::test::source_dir() / "tests" / "fuzz" / "corpus" / "mpeg4";
  auto load = [&](const char* name) { return read_binary_file(dir / name, 1 << 20); };
  for (const char* ok : {"hand-padding-stuffed-1.m4b", "hand-only-iframes.m4b", "hand-one-frame.m4b", "hand-escapes.m4b"}) {
    INFO(ok);
    const auto bytes = load(ok);
    MotionMatrix X;
    REQUIRE_NOTHROW(X = bap::test::decode_fresh(bytes, ok));
    CHECK(X.rows() >= 1);
  }
  // Escapes: raw zigzag 127 → Q = −64, step 16, from the I-frame's 0: −1024 units of 1e-5 rad.
  const MotionMatrix E = bap::test::decode_fresh(load("hand-escapes.m4b"), "hand-escapes.m4b");
  CHECK(E(1, 0) == Approx(-1024 * 1e-5 * 180 / M_PI));
  // From the stuffed-padding stream: a 1 in the padding, and one more zero byte after it.
  const auto good = load("hand-padding-stuffed-1.m4b");
  auto nonzero = good;
  nonzero[nonzero.size() - 5] |= std::byte{0x40};
  bap::test::reseal(nonzero);
  auto longer = good;
  longer.insert(longer.end() - 4, std::byte{0});
  bap::test::poke<std::uint32_t>(longer, 56, bap::test::peek<std::uint32_t>(longer, 56) + 1);
  bap::test::reseal(longer);
  for (const auto* bad : {&nonzero, &longer}) {
    try {
      bap::test::decode_fresh(*bad, "bad.m4b");
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("unexpected data after the last frame") != std::string::npos);
    }
  }
}
