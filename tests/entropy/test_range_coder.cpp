// The modern back end: range coder + Fenwick-tree models, and the order-0 yardstick.
#include <catch2/catch.hpp>

#include <random>
#include <vector>

#include "base/error.h"
#include "codecs/entropy/entropy_stats.h"
#include "codecs/entropy/fba_coder.h"
#include "codecs/entropy/range_coder.h"

using namespace bap;

namespace {
std::vector<int> draw_stream(std::mt19937& rng, int symbols, bool skewed, int count) {
  std::vector<int> out(count);
  std::geometric_distribution<int> mag(0.3);
  for (int& v : out) {
    if (skewed)
      v = std::clamp(symbols / 2 + (rng() & 1 ? mag(rng) : -mag(rng)), 0, symbols - 1);
    else
      v = std::uniform_int_distribution<int>(0, symbols - 1)(rng);
  }
  return out;
}
}  // namespace

TEST_CASE("Fenwick models adapt exactly like FBA models", "[entropy][rc]") {
  std::vector<int> sizes = {37};
  fba::ModelSet f(sizes);
  rc::ModelSet r(sizes);
  std::mt19937 rng(3);
  auto stream = draw_stream(rng, 37, true, 60000);
  for (int s : stream) {
    f[0].update(s);
    r[0].update(s);
  }
  REQUIRE(r[0].total() == f[0].total());
  for (int s = 0; s < 37; ++s) {
    REQUIRE(r[0].frequency(s) == f[0].frequency(s));
    REQUIRE(r[0].prefix(s) == static_cast<std::uint32_t>(f[0].total() - f[0].cumulative()[s]));
    std::uint32_t start = 0;
    REQUIRE(r[0].find(r[0].prefix(s), start) == s);
    REQUIRE(start == r[0].prefix(s));
  }
}

TEST_CASE("Range coder round-trips seeded random streams over alphabets 2..4000", "[entropy][rc]") {
  std::uint32_t seed = 11;
  for (int symbols : {2, 3, 10, 257, 1000, 4000}) {
    for (bool skewed : {false, true}) {
      std::mt19937 rng(seed++);
      auto stream = draw_stream(rng, symbols, skewed, 20000);
      std::vector<int> sizes = {symbols, 5};
      rc::ModelSet enc_models(sizes), dec_models(sizes);
      rc::Encoder enc(true);
      std::vector<std::uint16_t> raws;
      for (std::size_t i = 0; i < stream.size(); ++i) {
        enc.encode(enc_models[0], stream[i]);
        enc.encode(enc_models[1], static_cast<int>(i % 5));
        if (i % 97 == 0) {
          raws.push_back(static_cast<std::uint16_t>(rng()));
          enc.encode_raw16(raws.back());
        }
      }
      const double ideal = enc.ideal_bits();
      auto bytes = enc.finish();
      INFO("symbols=" << symbols << " skewed=" << skewed);
      REQUIRE(static_cast<double>(bytes.size()) <= ideal / 8 + 8);
      const std::string file = "test.rc";
      rc::Decoder dec(bytes, file, 0);
      std::size_t k = 0;
      for (std::size_t i = 0; i < stream.size(); ++i) {
        REQUIRE(dec.decode(dec_models[0]) == stream[i]);
        REQUIRE(dec.decode(dec_models[1]) == static_cast<int>(i % 5));
        if (i % 97 == 0) REQUIRE(dec.decode_raw16() == raws[k++]);
      }
      dec.finish();
      // Truncated: the stream runs past its end.
      std::vector<std::byte> cut(bytes.begin(), bytes.end() - 1);
      rc::ModelSet again(sizes);
      auto truncated = [&] {
        rc::Decoder d(cut, file, 0);
        for (std::size_t i = 0; i < stream.size(); ++i) {
          d.decode(again[0]);
          d.decode(again[1]);
          if (i % 97 == 0) d.decode_raw16();
        }
        d.finish();
      };
      REQUIRE_THROWS_AS(truncated(), InputError);
    }
  }
}

TEST_CASE("order0_bits is Σ count·log2(N/count)", "[entropy]") {
  std::vector<std::int32_t> two = {0, 0, 1, 1};
  REQUIRE(order0_bits(two) == Approx(4.0));
  std::vector<std::int32_t> one = {5, 5, 5};
  REQUIRE(order0_bits(one) == 0.0);
  std::vector<std::int32_t> skew = {1, 2, 2, 2};  // 1·2 + 3·log2(4/3)
  REQUIRE(order0_bits(skew) == Approx(2 + 3 * std::log2(4.0 / 3)));
  REQUIRE(order0_bits({}) == 0.0);
}
