#pragma once
// The MPEG-4 FBA adaptive arithmetic coder (ISO/IEC 14496-2, face and body animation): 16-bit
// registers, descending cumulative frequency tables starting at all ones, bits to follow, a flush at
// the end of every frame, and zero-run stuffing (a 1 after 22 consecutive 0s). The decoder keeps the
// linear symbol search of FBA decoders: that is the decode cost the paper measures against.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "codecs/entropy/impl/stuffed_bits.h"

namespace bap::fba {

inline constexpr std::uint32_t kQ1 = 16384, kQ2 = 32768, kQ3 = 49152, kTop = 65535;
inline constexpr std::uint16_t kMaxFrequency = 16383;
// Alphabets must stay well under kMaxFrequency, or halving could not bring the total back down.
inline constexpr int kMaxSymbols = 8192;

// A view over one adaptive model: cum[0] = total ≥ cum[1] ≥ … ≥ cum[symbols] = 0, and symbol s
// owns [cum[s+1], cum[s]).
class ModelRef {
 public:
  ModelRef(std::uint16_t* cum, int symbols) : cum_(cum), symbols_(symbols) {}
  int symbols() const { return symbols_; }
  std::uint16_t total() const { return cum_[0]; }
  std::uint16_t frequency(int s) const { return static_cast<std::uint16_t>(cum_[s] - cum_[s + 1]); }
  const std::uint16_t* cumulative() const { return cum_; }
  void reset();           // every frequency 1
  void update(int s);     // halves with (f+1)/2 once the total reaches kMaxFrequency, then counts s

 private:
  void halve();
  std::uint16_t* cum_;
  int symbols_;
};

// Many models (one per column) in one buffer, so a decode allocates once and never per frame.
class ModelSet {
 public:
  ModelSet() = default;
  explicit ModelSet(std::span<const int> symbols_per_model);  // throws UsageError outside 2..kMaxSymbols
  std::size_t size() const { return symbols_.size(); }
  ModelRef operator[](std::size_t i) { return {cum_.data() + offset_[i], symbols_[i]}; }
  void reset_all();
  std::size_t table_bytes() const { return cum_.size() * sizeof(std::uint16_t); }

 private:
  std::vector<std::uint16_t> cum_;
  std::vector<std::uint32_t> offset_;
  std::vector<int> symbols_;
};

class Encoder {
 public:
  // track_ideal_bits: also sum −log2 p per symbol (a log2 each), for reports; off in timed encodes.
  explicit Encoder(bool track_ideal_bits = false) : track_ideal_(track_ideal_bits) {}
  void encode(ModelRef model, int symbol);   // codes s under the model, then updates it
  void encode_uniform_byte(std::uint8_t v);  // a static 256-symbol model, for escaped raw values
  void end_frame();                          // encoder_flush, then fresh registers for the next frame
  // Byte-aligns with zero bits and hands the bytes over (the encoder is then empty).
  std::vector<std::byte> finish() { return bits_.finish(); }

  std::size_t bits() const { return bits_.bits(); }
  std::size_t stuffed_bits() const { return bits_.stuffed(); }
  std::size_t frames() const { return frames_; }
  // Σ −log2 p of every coded symbol under the model it was coded with (8 per uniform byte); 0 unless
  // tracked.
  double ideal_bits() const { return ideal_bits_; }

 private:
  void code(std::uint32_t upper, std::uint32_t lower, std::uint32_t total);
  void send_bit(int bit);
  impl::StuffedBitWriter bits_;
  std::uint32_t low_ = 0, high_ = kTop, opposite_bits_ = 0;
  std::size_t frames_ = 0;
  bool track_ideal_;
  double ideal_bits_ = 0;
};

// Decodes one segment: frames are contiguous in its bit stream, each ending with the encoder's flush.
// Throws InputError naming `file` and the byte offset (base_offset + position in the segment).
class Decoder {
 public:
  Decoder(std::span<const std::byte> segment, const std::string& file, std::size_t base_offset)
      : bits_(segment, file, base_offset) {}
  void begin_frame();
  int decode(ModelRef model);  // linear search, then the same update as the encoder
  std::uint8_t decode_uniform_byte();
  // Steps back to the bit after this frame's flush (the decoder reads 16 bits ahead); throws when
  // the frame runs past the end of the segment.
  void end_frame();
  // Checks nothing but zero padding follows the last frame.
  void finish() const { bits_.expect_end(); }

 private:
  void narrow(std::uint32_t upper, std::uint32_t lower, std::uint32_t total, std::uint32_t length);
  impl::StuffedBitReader bits_;
  std::uint32_t low_ = 0, high_ = kTop, value_ = 0;
  std::uint64_t frame_start_ = 0, shifts_ = 0;
};

}  // namespace bap::fba
