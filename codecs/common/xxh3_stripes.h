#pragma once
// XXH3-64 (seed 0, default secret) of one buffer, computed 64-byte stripe by stripe so that a loop
// can interleave the hashing with its own work: the BAP-Indexing decoder verifies its input this way
// while it decodes (codecs/bapindex/impl/decode_avx512.cpp), on execution ports its own loop leaves
// idle. It is XXH3's long-input algorithm step by step, not another hash: digest() equals libxxhash's
// XXH3_64bits(data, len) (tests/common/test_xxh3_stripes.cpp).
#include <cstddef>
#include <cstdint>
#include <span>

namespace bap {

struct Xxh3Stripes {
  static constexpr std::size_t kMinBytes = 241;  // shorter inputs take XXH3's short-input paths
  static constexpr std::size_t kStripeBytes = 64;
  static constexpr std::size_t kStripesPerBlock = 16;  // then the accumulators are scrambled
  static constexpr std::size_t kScrambleSecret = 128;  // secret offset of the scramble key

  explicit Xxh3Stripes(std::span<const std::byte> bytes);  // bytes.size() ≥ kMinBytes

  // XXH3's 8 accumulators. XXH3 adds each stripe's 8 input words to the swapped lanes (acc[i ^ 1] +=
  // word i); `pending` sums those words and is added once per block, before the scramble, which
  // gives the same 64-bit sums with one swap per block instead of one per stripe.
  alignas(64) std::uint64_t acc[8];
  alignas(64) std::uint64_t pending[8];
  const std::byte* data;
  std::size_t len;
  std::size_t stripes;  // regular stripes, (len − 1) / 64; XXH3 then adds the last 64 bytes once more
  std::size_t next = 0;  // regular stripes accumulated so far, by whoever runs them

  // XXH3's default 192-byte secret: stripe s uses key bytes [8·(s mod 16), +64).
  static const std::uint8_t* secret();

  // Accumulates up to `count` more regular stripes, portably (a SIMD loop runs its own).
  void accumulate(std::size_t count);
  // Runs the stripes not yet accumulated and XXH3's finish. If none were run, hashes the whole
  // buffer with libxxhash's dispatched XXH3 instead (the same value, faster than stripe by stripe).
  std::uint64_t digest();
};

}  // namespace bap
