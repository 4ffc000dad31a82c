#pragma once
// MSB-first bit streams with MPEG-4's zero-run stuffing: a 1 is inserted after every 22
// consecutive 0s and removed by the reader. Private to the FBA coder.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "base/error.h"

namespace bap::fba::impl {

inline constexpr int kStuffingZeros = 22;

class StuffedBitWriter {
 public:
  void put(int bit) {
    put_raw(bit);
    if (bit) {
      zero_run_ = 0;
    } else if (++zero_run_ == kStuffingZeros) {
      put_raw(1);
      zero_run_ = 0;
      ++stuffed_;
    }
  }
  std::size_t bits() const { return bits_; }
  std::size_t stuffed() const { return stuffed_; }
  // Pads with 0s up to a byte boundary. The padding obeys the stuffing rule like any other bits,
  // because the reader applies it to every bit it reads (a stuffed 1 may push the end one byte on).
  std::vector<std::byte> finish() {
    while (bits_ % 8) put(0);
    acc_ = 0;
    bits_ = 0;
    zero_run_ = 0;
    return std::move(bytes_);
  }

 private:
  void put_raw(int bit) {
    acc_ = static_cast<std::uint8_t>((acc_ << 1) | bit);
    if (++bits_ % 8 == 0) {
      bytes_.push_back(static_cast<std::byte>(acc_));
      acc_ = 0;
    }
  }
  std::vector<std::byte> bytes_;
  std::uint8_t acc_ = 0;
  std::size_t bits_ = 0, stuffed_ = 0;
  int zero_run_ = 0;
};

// Reads logical (de-stuffed) bits. Reads past the end give 0s (the arithmetic decoder looks 16 bits
// ahead); it remembers the state after each of the last 32 logical bits so the decoder can step
// back to the end of a frame, and only then is running past the end an error.
class StuffedBitReader {
 public:
  StuffedBitReader(std::span<const std::byte> data, const std::string& file, std::size_t base_offset)
      : data_(reinterpret_cast<const std::uint8_t*>(data.data())), nbits_(data.size() * 8), file_(file),
        base_(base_offset) {}

  int get() {
    int bit = 0;
    if (phys_ < nbits_) {
      bit = (data_[phys_ >> 3] >> (7 - (phys_ & 7))) & 1;
      ++phys_;
      if (bit) {
        zero_run_ = 0;
      } else if (++zero_run_ == kStuffingZeros) {
        zero_run_ = 0;
        if (phys_ < nbits_) {
          if (!((data_[phys_ >> 3] >> (7 - (phys_ & 7))) & 1))
            throw InputError::at_byte(file_, base_ + phys_ / 8,
                                      "zero-run stuffing violated: 22 zero bits not followed by a 1");
        }
        ++phys_;
      }
    } else if (++phys_ > nbits_ + 32) {
      past_end();
    }
    ring_[logical_ & kRingMask] = {phys_, zero_run_};
    ++logical_;
    return bit;
  }

  std::uint64_t logical() const { return logical_; }
  // Back to the state after `position` logical bits (at most 32 behind, and at least 1 bit read).
  void rewind_to(std::uint64_t position) {
    const Mark& m = ring_[(position - 1) & kRingMask];
    phys_ = m.phys;
    zero_run_ = m.zero_run;
    logical_ = position;
    if (phys_ > nbits_) past_end();
  }
  // What follows the last frame must be exactly the writer's padding: logical 0s, stuffed, up to
  // the first byte boundary.
  void expect_end() const {
    std::size_t p = phys_;
    int run = zero_run_;
    bool ok = p <= nbits_;
    auto bit_at = [&](std::size_t i) { return i < nbits_ ? (data_[i >> 3] >> (7 - (i & 7))) & 1 : -1; };
    while (ok && p % 8) {
      ok = bit_at(p++) == 0;
      if (ok && ++run == kStuffingZeros) {
        ok = bit_at(p++) == 1;
        run = 0;
      }
    }
    if (!ok || p != nbits_)
      throw InputError::at_byte(file_, base_ + std::min(p, nbits_) / 8,
                                "unexpected data after the last frame of the segment");
  }
  [[noreturn]] void past_end() const {
    throw InputError::at_byte(file_, base_ + nbits_ / 8, "arithmetic-coded symbol stream runs past its end");
  }

 private:
  struct Mark {
    std::size_t phys;
    int zero_run;
  };
  static constexpr std::uint64_t kRingMask = 31;
  const std::uint8_t* data_;
  std::size_t nbits_;
  const std::string& file_;
  std::size_t base_;
  std::size_t phys_ = 0;
  int zero_run_ = 0;
  std::uint64_t logical_ = 0;
  Mark ring_[kRingMask + 1]{};
};

}  // namespace bap::fba::impl
