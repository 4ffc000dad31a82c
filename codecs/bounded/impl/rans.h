#pragma once
// 16-way interleaved rANS (32-bit states, 16-bit renormalisation, kProbBits-bit probabilities):
// symbol i of a segment belongs to state i mod 16, all states share one word stream. A coded value
// is two steps of its state: the high part z >> b through a model table, then b low bits uniformly.
#include <cstdint>
#include <vector>

#include "codecs/bounded/impl/container.h"
#include "codecs/bounded/impl/models.h"

namespace bap::bounded::impl {

// Encodes in reverse: push() the steps of the last symbol first (its low bits, then its high part).
class RansEncoder {
 public:
  RansEncoder() { state_.fill(kRansLow); }
  void put(int lane, std::uint32_t start, std::uint32_t freq, int prob_bits) {
    std::uint32_t& x = state_[static_cast<std::size_t>(lane)];
    const std::uint32_t x_max = ((kRansLow >> prob_bits) << 16) * freq;
    if (x >= x_max) {
      words_.push_back(static_cast<std::uint16_t>(x & 0xffff));
      x >>= 16;
    }
    x = ((x / freq) << prob_bits) + (x % freq) + start;
  }
  // The segment's rANS bytes: kLanes final states, then the words in decode order.
  void finish(std::vector<std::byte>& out) const;

 private:
  std::array<std::uint32_t, kLanes> state_;
  std::vector<std::uint16_t> words_;
};

}  // namespace bap::bounded::impl
