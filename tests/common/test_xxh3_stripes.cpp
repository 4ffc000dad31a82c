// Xxh3Stripes against libxxhash's own XXH3_64bits: whichever stripes run in pieces, the digest is
// the library's value, on lengths around XXH3's stripe (64) and block (1024) boundaries.
#include <catch2/catch.hpp>

#include <random>
#include <vector>
#include <xxhash.h>

#include "codecs/common/xxh3_stripes.h"

using bap::Xxh3Stripes;

namespace {

std::vector<std::byte> random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::byte> v(n);
  for (auto& b : v) b = static_cast<std::byte>(rng() & 0xff);
  return v;
}

}  // namespace

TEST_CASE("XXH3 run stripe by stripe equals libxxhash's XXH3_64bits", "[common][checksum]") {
  for (std::size_t len : {std::size_t{241}, std::size_t{255}, std::size_t{256}, std::size_t{1024}, std::size_t{1025},
                          std::size_t{1088}, std::size_t{1089}, std::size_t{2049}, std::size_t{5000}, std::size_t{22544}}) {
    const std::vector<std::byte> data = random_bytes(len, static_cast<unsigned>(len));
    const std::uint64_t want = XXH3_64bits(data.data(), data.size());
    INFO("length " << len);
    {
      Xxh3Stripes whole(data);  // nothing run: digest hashes the buffer itself
      CHECK(whole.digest() == want);
    }
    CHECK(Xxh3Stripes(data).stripes == (len - 1) / 64);
    for (std::size_t first : {std::size_t{1}, std::size_t{15}, std::size_t{16}, std::size_t{17}, (len - 1) / 64}) {
      Xxh3Stripes h(data);
      h.accumulate(first);
      h.accumulate(3);  // in two pieces, crossing a block's end for some
      INFO("first " << first);
      CHECK(h.digest() == want);
    }
  }
}

TEST_CASE("a changed byte changes the stripe-by-stripe digest as it changes XXH3", "[common][checksum]") {
  std::vector<std::byte> data = random_bytes(3000, 7);
  for (std::size_t at : {std::size_t{0}, std::size_t{1023}, std::size_t{2935}, std::size_t{2999}}) {
    std::vector<std::byte> changed = data;
    changed[at] ^= std::byte{1};
    Xxh3Stripes h(changed);
    h.accumulate(5);
    INFO("byte " << at);
    CHECK(h.digest() == XXH3_64bits(changed.data(), changed.size()));
    CHECK(XXH3_64bits(changed.data(), changed.size()) != XXH3_64bits(data.data(), data.size()));
  }
}
