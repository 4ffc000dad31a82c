// The peer codecs on the real clips: round trip within the quantisation bound (measured against the
// original), the same reconstruction as mpeg4's closed loop, the int16/int32 layout, and bad input.
#include <catch2/catch.hpp>
#include <htscodecs/rANS_static4x16.h>

#include <cmath>
#include <cstring>
#include <map>
#include <numbers>

#include "codecs/codec.h"
#include "base/checksum.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/metrics.h"
#include "codecs/motion/resample.h"
#include "codecs/mpeg4/mpeg4.h"
#include "codecs/peers/container.h"
#include "codecs/peers/peers.h"
#include "codecs/peers/quantized.h"
#include "test_data.h"

using namespace bap;

namespace {

const Motion& clip(const std::string& name) {
  static std::map<std::string, Motion> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, read_motion(test::data_file(name + ".amc"))).first;
  return it->second;
}

MotionMatrix decode_fresh(const Codec& c, std::span<const std::byte> bytes) {
  const StreamInfo info = c.stream_info(bytes, "t.bin");
  MotionMatrix X(info.frames, info.dofs);
  X.setConstant(std::numeric_limits<float>::quiet_NaN());
  c.decode(bytes, X, "t.bin");
  return X;
}

// Largest |original − decoded| of any value, in the codec's units (1e-5 rad, 1e-5 length units).
double max_error_units(const Motion& m, const MotionMatrix& X) {
  double worst = 0;
  for (Eigen::Index c = 0; c < m.dofs(); ++c) {
    const bool rot = is_rotation(m.columns[static_cast<std::size_t>(c)].dof);
    const double f = rot ? (std::numbers::pi / 180.0) / 1e-5 : 1.0 / 1e-5;
    for (Eigen::Index t = 0; t < m.frames(); ++t)
      worst = std::max(worst, std::abs(static_cast<double>(m.X(t, c)) - static_cast<double>(X(t, c))) * f);
  }
  return worst;
}

void reseal(std::vector<std::byte>& b) {
  const std::uint32_t sum = checksum32(std::span(b).first(b.size() - 4));
  std::memcpy(b.data() + b.size() - 4, &sum, 4);
}

std::string reason_of(const Codec& c, const std::vector<std::byte>& b) {
  try {
    (void)decode_fresh(c, b);
  } catch (const InputError& e) {
    CHECK(e.file() == "t.bin");
    CHECK(e.where() == InputError::Where::byte);
    return e.reason();
  }
  return "accepted";
}

const std::vector<std::string> kQuant = {"quant-zstd", "quant-xz", "quant-rans", "quant-brotli"};

}  // namespace

TEST_CASE("quant peers decode exactly mpeg4's closed-loop reconstruction, within step/2 of the original") {
  for (const std::string& name : kQuant)
    for (const std::string clipname : {"02_03", "05_02", "16_05"})
      for (int step : {1, 16, 1024}) {
        INFO(name << " " << clipname << " step " << step);
        const Motion& m = clip(clipname);
        const auto codec = find_codec(name).create({{"step", std::to_string(step)}});
        const Encoded e = codec->encode(m);
        REQUIRE(e.bytes.size() == e.size.total());
        const MotionMatrix X = decode_fresh(*codec, e.bytes);
        mpeg4::Params p;
        p.step = step;
        const MotionMatrix ref = mpeg4::closed_loop_reference(m, p);
        REQUIRE(std::memcmp(X.data(), ref.data(), sizeof(float) * static_cast<std::size_t>(X.size())) == 0);
        // Closed loop: each value within q/2 of its rounded unit, plus half a unit of rounding and float slack.
        const double err = max_error_units(m, X);
        CHECK(err <= step / 2.0 + 0.5 + 1e-3 * std::max(1.0, step / 2.0) + 0.6);
        if (step == 1024) CHECK(err > 1);  // the quantiser really was applied
      }
}

TEST_CASE("quant peers store int16 when every difference fits and int32 otherwise") {
  const Motion& m = clip("02_03");
  const auto q16 = peers::quantize_columns(m, 16);
  CHECK(q16.header.width == 2);
  CHECK(q16.raw.size() == static_cast<std::size_t>((m.frames() - 1) * m.dofs()) * 2);
  // Step 1 at 33 fps makes some frame-to-frame differences exceed 32767 units (0.33 rad).
  Motion fast = resample(m, 4);
  const auto q1 = peers::quantize_columns(fast, 1);
  CHECK(q1.header.width == 4);
  const auto codec = find_codec("quant-xz").create({{"step", "1"}});
  const Encoded e = codec->encode(fast);
  const MotionMatrix X = decode_fresh(*codec, e.bytes);
  mpeg4::Params p;
  p.step = 1;
  const MotionMatrix ref = mpeg4::closed_loop_reference(fast, p);
  CHECK(std::memcmp(X.data(), ref.data(), sizeof(float) * static_cast<std::size_t>(X.size())) == 0);
}

TEST_CASE("quant-rans: order 0, order 1 and both layouts round trip — each payload is htscodecs' own stream") {
  const Motion& m = clip("05_02");
  // The integers zig-zagged in the test (FORMAT.md: 2v for v ≥ 0, −2v−1 otherwise), then htscodecs
  // called directly with the flags FORMAT.md names: the container must hold exactly that stream.
  const peers::QuantizedColumns q = peers::quantize_columns(m, 16);
  std::vector<unsigned char> zz(q.raw.size());
  const std::size_t w = q.header.width;
  for (std::size_t i = 0; i + w <= q.raw.size(); i += w) {
    std::int64_t v = 0;
    if (w == 2) {
      std::int16_t x;
      std::memcpy(&x, q.raw.data() + i, 2);
      v = x;
    } else {
      std::int32_t x;
      std::memcpy(&x, q.raw.data() + i, 4);
      v = x;
    }
    const std::uint64_t z = v >= 0 ? 2 * static_cast<std::uint64_t>(v) : 2 * static_cast<std::uint64_t>(-v) - 1;
    for (std::size_t k = 0; k < w; ++k) zz[i + k] = static_cast<unsigned char>(z >> (8 * k));
  }
  const std::size_t header = 64 + 5 * static_cast<std::size_t>(m.dofs());  // 64 + m kinds + 4m intra row
  MotionMatrix first;
  for (const int order : {0, 1})
    for (const bool planes : {true, false}) {
      INFO("order " << order << (planes ? " planes" : " bytes"));
      const auto c = find_codec("quant-rans").create({{"order", std::to_string(order)},
                                                      {"layout", planes ? "planes" : "bytes"}});
      const Encoded e = c->encode(m);
      int flags = order | RANS_ORDER_X32;
      if (planes) flags |= RANS_ORDER_STRIPE | static_cast<int>(w << 8);
      std::vector<unsigned char> ref(rans_compress_bound_4x16(static_cast<unsigned>(zz.size()), flags));
      unsigned ref_size = static_cast<unsigned>(ref.size());
      REQUIRE(rans_compress_to_4x16(zz.data(), static_cast<unsigned>(zz.size()), ref.data(), &ref_size, flags));
      REQUIRE(e.bytes.size() == header + ref_size + 4);
      CHECK(std::memcmp(e.bytes.data() + header, ref.data(), ref_size) == 0);
      CHECK(static_cast<std::uint8_t>(e.bytes[7]) == (order | (planes ? 2 : 0)));  // the variant byte
      const MotionMatrix X = decode_fresh(*c, e.bytes);
      if (first.size() == 0) first = X;
      CHECK(std::memcmp(X.data(), first.data(), sizeof(float) * static_cast<std::size_t>(X.size())) == 0);
    }
}

TEST_CASE("zfp keeps every value within its tolerance, and a larger tolerance gives fewer bytes") {
  for (const std::string clipname : {"02_03", "16_05"}) {
    const Motion& m = clip(clipname);
    std::size_t prev = SIZE_MAX;
    for (double tol : {0.5, 8.0, 128.0, 2048.0}) {
      INFO(clipname << " tolerance " << tol);
      const auto c = find_codec("zfp").create({{"tolerance", std::to_string(tol)}});
      const Encoded e = c->encode(m);
      const MotionMatrix X = decode_fresh(*c, e.bytes);
      const double err = max_error_units(m, X);
      // float32 output: half an ulp of the largest value (|x| < 2^22 units) on top of zfp's bound.
      CHECK(err <= tol + 0.25);
      if (tol >= 128) CHECK(err > 1);
      CHECK(e.bytes.size() < prev);
      prev = e.bytes.size();
    }
  }
}

TEST_CASE("peer streams carry the skeleton hash — decode_motion rejects another skeleton") {
  const Motion& jog = clip("02_03");
  const Motion& jump = clip("16_01");
  for (const std::string name : {"quant-zstd", "quant-xz", "quant-rans", "quant-brotli", "zfp"}) {
    const auto c = find_codec(name).create({});
    const Encoded e = c->encode(jog);
    CHECK(&codec_for_stream(e.bytes, "t.bin") == &find_codec(name));
    CHECK(c->stream_info(e.bytes, "t.bin").skeleton_hash == jog.skeleton.layout_hash());
    if (jump.skeleton.layout_hash() != jog.skeleton.layout_hash())
      CHECK_THROWS_AS(decode_motion(e.bytes, "t.bin", jump.skeleton), InputError);
    const Motion back = decode_motion(e.bytes, "t.bin", jog.skeleton);
    CHECK(back.frames() == jog.frames());
  }
}

TEST_CASE("peers reject bad input with a byte offset and a reason") {
  const Motion& m = clip("02_03");
  for (const std::string name : {"quant-zstd", "quant-xz", "quant-rans", "quant-brotli", "zfp"}) {
    INFO(name);
    const auto c = find_codec(name).create({});
    const std::vector<std::byte> good = c->encode(m).bytes;
    // truncated, at every length class
    for (std::size_t len : {std::size_t{0}, std::size_t{3}, std::size_t{40}, good.size() / 2, good.size() - 1}) {
      std::vector<std::byte> b(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(len));
      CHECK(reason_of(*c, b) != "accepted");
    }
    // a flipped payload byte: the checksum catches it
    auto flipped = good;
    flipped[good.size() / 2] ^= std::byte{0x40};
    CHECK(reason_of(*c, flipped).find("checksum") != std::string::npos);
    // absurd frame count, resealed: the sizes are checked before anything is allocated
    auto absurd = good;
    const std::uint32_t frames = 1u << 26;
    std::memcpy(absurd.data() + 8, &frames, 4);
    reseal(absurd);
    CHECK(reason_of(*c, absurd).find("absurd") != std::string::npos);
    // a frame count the payload cannot hold, resealed
    auto more = good;
    const std::uint32_t n2 = static_cast<std::uint32_t>(m.frames()) * 2;
    std::memcpy(more.data() + 8, &n2, 4);
    reseal(more);
    CHECK(reason_of(*c, more) != "accepted");
    // garbage payload, resealed: the library rejects it, or (zfp) it decodes to something finite
    auto garbage = good;
    const std::size_t start = peers::kFixedHeaderBytes + static_cast<std::size_t>(m.dofs()) * 5 + 2;
    for (std::size_t i = start; i + 4 < garbage.size(); ++i) garbage[i] = std::byte{static_cast<unsigned char>(i * 131)};
    reseal(garbage);
    try {
      const MotionMatrix X = decode_fresh(*c, garbage);
      CHECK(name == "zfp");
      CHECK(X.allFinite());
    } catch (const InputError& e) {
      CHECK(!e.reason().empty());
    }
  }
}

TEST_CASE("peer options: defaults documented, bad values are usage errors, grids are non-empty") {
  for (const std::string name : {"quant-zstd", "quant-xz", "quant-rans", "quant-brotli", "zfp"}) {
    const CodecEntry& e = find_codec(name);
    CHECK(!e.options.empty());
    REQUIRE(!e.frontier_sweep.empty());
    const auto full = e.frontier_grid(false), reduced = e.frontier_grid(true);
    CHECK(full.size() > reduced.size());
    CHECK(reduced.size() >= 5);
    for (const auto& o : reduced) CHECK_NOTHROW(e.create(o));
    CHECK_THROWS_AS(e.create({{"bogus", "1"}}), UsageError);
  }
  CHECK_THROWS_AS(find_codec("quant-zstd").create({{"step", "0"}}), UsageError);
  CHECK_THROWS_AS(find_codec("quant-zstd").create({{"level", "23"}}), UsageError);
  CHECK_THROWS_AS(find_codec("quant-xz").create({{"preset", "10"}}), UsageError);
  CHECK_THROWS_AS(find_codec("quant-rans").create({{"order", "2"}}), UsageError);
  CHECK_THROWS_AS(find_codec("zfp").create({{"tolerance", "nan"}}), UsageError);
  CHECK_NOTHROW(find_codec("quant-xz").create({{"preset", "6"}}));
}
