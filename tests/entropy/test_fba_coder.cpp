// The FBA adaptive arithmetic coder on seeded random streams and hand-made corner cases.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "base/error.h"
#include "codecs/entropy/fba_coder.h"

using namespace bap;

namespace {

// One coded item: a symbol for model `model`, or (model = -1) a raw byte through the uniform model.
struct Item {
  int model;
  int value;
};
using Frames = std::vector<std::vector<Item>>;

int draw(std::mt19937& rng, int symbols, bool skewed) {
  if (!skewed) return std::uniform_int_distribution<int>(0, symbols - 1)(rng);
  // Laplacian around the middle, like quantized residuals; clipped to the alphabet.
  std::geometric_distribution<int> mag(0.35);
  const int centre = symbols / 2;
  int v = centre + (rng() & 1 ? mag(rng) : -mag(rng));
  return std::clamp(v, 0, symbols - 1);
}

Frames random_frames(std::uint32_t seed, const std::vector<int>& alphabets, int frames, bool skewed) {
  std::mt19937 rng(seed);
  Frames out(frames);
  for (auto& f : out) {
    const int items = std::uniform_int_distribution<int>(0, 40)(rng);  // empty frames included
    for (int i = 0; i < items; ++i) {
      const int m = std::uniform_int_distribution<int>(0, static_cast<int>(alphabets.size()) - 1)(rng);
      if (rng() % 50 == 0) {
        f.push_back({-1, static_cast<int>(rng() & 0xFF)});
      } else {
        f.push_back({m, draw(rng, alphabets[m], skewed)});
      }
    }
  }
  return out;
}

struct Coded {
  std::vector<std::byte> bytes;
  double ideal_bits;
  std::size_t bits, stuffed;
};

Coded encode(const Frames& frames, const std::vector<int>& alphabets) {
  fba::ModelSet models(alphabets);
  fba::Encoder enc(true);
  for (const auto& f : frames) {
    for (const auto& it : f) {
      if (it.model < 0)
        enc.encode_uniform_byte(static_cast<std::uint8_t>(it.value));
      else
        enc.encode(models[it.model], it.value);
    }
    enc.end_frame();
  }
  Coded c;
  c.ideal_bits = enc.ideal_bits();
  c.bits = enc.bits();
  c.stuffed = enc.stuffed_bits();
  c.bytes = enc.finish();
  return c;
}

Frames decode(std::span<const std::byte> bytes, const Frames& shape, const std::vector<int>& alphabets) {
  const std::string file = "test.bits";
  fba::ModelSet models(alphabets);
  fba::Decoder dec(bytes, file, 0);
  Frames out(shape.size());
  for (std::size_t t = 0; t < shape.size(); ++t) {
    dec.begin_frame();
    for (const auto& it : shape[t]) {
      const int v = it.model < 0 ? dec.decode_uniform_byte() : dec.decode(models[it.model]);
      out[t].push_back({it.model, v});
    }
    dec.end_frame();
  }
  dec.finish();
  return out;
}

bool same(const Frames& a, const Frames& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t t = 0; t < a.size(); ++t) {
    if (a[t].size() != b[t].size()) return false;
    for (std::size_t i = 0; i < a[t].size(); ++i)
      if (a[t][i].value != b[t][i].value) return false;
  }
  return true;
}

std::size_t longest_zero_run(const std::vector<std::byte>& bytes, std::size_t bits) {
  std::size_t run = 0, best = 0;
  for (std::size_t i = 0; i < bits; ++i) {
    const int bit = (std::to_integer<int>(bytes[i / 8]) >> (7 - i % 8)) & 1;
    run = bit ? 0 : run + 1;
    best = std::max(best, run);
  }
  return best;
}

}  // namespace

TEST_CASE("FBA model starts at all ones, counts symbols and halves with (f+1)/2", "[entropy][fba]") {
  std::vector<int> sizes = {5};
  fba::ModelSet set(sizes);
  auto m = set[0];
  REQUIRE(m.total() == 5);
  for (int s = 0; s < 5; ++s) REQUIRE(m.frequency(s) == 1);
  // A reference frequency array driven the same way.
  std::vector<int> ref(5, 1);
  std::mt19937 rng(7);
  for (int i = 0; i < 40000; ++i) {
    const int s = rng() % 10 < 7 ? 2 : static_cast<int>(rng() % 5);
    int total = 0;
    for (int f : ref) total += f;
    if (total >= fba::kMaxFrequency)
      for (int& f : ref) f = (f + 1) / 2;
    ++ref[s];
    m.update(s);
    REQUIRE(m.total() <= fba::kMaxFrequency);
  }
  for (int s = 0; s < 5; ++s) REQUIRE(m.frequency(s) == ref[s]);
  // Descending table with cum[symbols] = 0.
  for (int s = 0; s < 5; ++s) REQUIRE(m.cumulative()[s] > m.cumulative()[s + 1]);
  REQUIRE(m.cumulative()[5] == 0);
}

TEST_CASE("FBA coder round-trips seeded random streams over alphabets 2..4000", "[entropy][fba]") {
  const std::vector<std::vector<int>> alphabet_sets = {{2}, {3, 2}, {17, 64, 5}, {255, 1000}, {4000}, {4000, 2, 300}};
  std::uint32_t seed = 1;
  for (const auto& alphabets : alphabet_sets) {
    for (bool skewed : {false, true}) {
      const int frames = 300;
      Frames in = random_frames(seed++, alphabets, frames, skewed);
      Coded c = encode(in, alphabets);
      INFO("alphabets[0]=" << alphabets[0] << " skewed=" << skewed << " bytes=" << c.bytes.size());
      REQUIRE(same(decode(c.bytes, in, alphabets), in));
      // The coder is efficient for its model: at most 2 bytes per frame (flush, stuffing) over ideal.
      REQUIRE(static_cast<double>(c.bytes.size()) <= c.ideal_bits / 8 + 2.0 * frames + 1);
      REQUIRE(c.bits >= 2u * frames);  // every flush costs at least 2 bits
    }
  }
}

TEST_CASE("FBA coder: long zero runs trigger stuffing and still decode", "[entropy][fba]") {
  // The last symbol owns the bottom of the interval, so repeating it emits runs of 0 bits.
  const std::vector<int> alphabets = {2};
  // At p(1) → 16382/16383 that takes about 10^5 symbols per 22 zero bits; the flush resets the registers.
  Frames in(3);
  for (auto& f : in) f.assign(300000, Item{0, 1});
  Coded c = encode(in, alphabets);
  REQUIRE(c.stuffed > 0);
  REQUIRE(longest_zero_run(c.bytes, c.bits) <= 22);
  REQUIRE(same(decode(c.bytes, in, alphabets), in));
  // Raw 0xFF bytes own the bottom 1/256 of the uniform model: 8 zero bits each.
  Frames raw(4);
  for (auto& f : raw) f.assign(16, Item{-1, 0xFF});
  Coded r = encode(raw, alphabets);
  REQUIRE(r.stuffed > 0);
  REQUIRE(same(decode(r.bytes, raw, alphabets), raw));
}

TEST_CASE("FBA decoder rejects truncated streams, trailing data and broken stuffing", "[entropy][fba]") {
  const std::vector<int> alphabets = {40, 7};
  Frames in = random_frames(99, alphabets, 120, true);
  Coded c = encode(in, alphabets);
  REQUIRE(c.bytes.size() > 10);
  for (std::size_t cut : {std::size_t{1}, std::size_t{2}, c.bytes.size() / 2, c.bytes.size() - 1}) {
    std::vector<std::byte> shorter(c.bytes.begin(), c.bytes.end() - static_cast<std::ptrdiff_t>(cut));
    REQUIRE_THROWS_AS(decode(shorter, in, alphabets), InputError);
  }
  auto longer = c.bytes;
  longer.push_back(std::byte{0x5A});
  REQUIRE_THROWS_AS(decode(longer, in, alphabets), InputError);
  // 24 zero bits: the 23rd should have been a stuffed 1.
  std::vector<std::byte> zeros(8, std::byte{0});
  const std::string file = "zeros.bits";
  std::vector<int> two = {2};
  fba::ModelSet models(two);
  fba::Decoder dec(zeros, file, 0);
  auto run = [&] {
    dec.begin_frame();
    for (int i = 0; i < 1000; ++i) dec.decode(models[0]);
  };
  REQUIRE_THROWS_AS(run(), InputError);
}

TEST_CASE("FBA decoder: an empty or garbage stream never reads out of bounds", "[entropy][fba]") {
  const std::vector<int> alphabets = {300};
  std::mt19937 rng(5);
  const std::string file = "garbage.bits";
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::byte> junk(rng() % 16);
    for (auto& b : junk) b = static_cast<std::byte>(rng() | 1);  // no stuffing violations
    fba::ModelSet models(alphabets);
    fba::Decoder dec(junk, file, 0);
    bool threw = false;
    try {
      for (int t = 0; t < 20; ++t) {
        dec.begin_frame();
        for (int i = 0; i < 30; ++i) {
          const int s = dec.decode(models[0]);
          REQUIRE(s < 300);
        }
        dec.end_frame();
      }
    } catch (const InputError&) {
      threw = true;
    }
    REQUIRE(threw);  // 20 frames of 30 symbols cannot fit in < 16 bytes of input
  }
}
