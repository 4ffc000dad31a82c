#include "codecs/entropy/fba_coder.h"

#include <fmt/format.h>

#include <cmath>

namespace bap::fba {

void ModelRef::reset() {
  for (int i = 0; i <= symbols_; ++i) cum_[i] = static_cast<std::uint16_t>(symbols_ - i);
}

void ModelRef::halve() {
  std::uint16_t next_old = 0, acc = 0;
  for (int i = symbols_ - 1; i >= 0; --i) {
    const std::uint16_t old = cum_[i];
    acc = static_cast<std::uint16_t>(acc + (old - next_old + 1) / 2);
    next_old = old;
    cum_[i] = acc;
  }
}

void ModelRef::update(int s) {
  if (cum_[0] >= kMaxFrequency) halve();
  for (int i = s; i >= 0; --i) ++cum_[i];
}

ModelSet::ModelSet(std::span<const int> symbols_per_model) {
  std::size_t total = 0;
  for (int s : symbols_per_model) {
    if (s < 2 || s > kMaxSymbols)
      throw UsageError(fmt::format("FBA model alphabet of {} symbols is outside 2..{}", s, kMaxSymbols));
    offset_.push_back(static_cast<std::uint32_t>(total));
    symbols_.push_back(s);
    total += static_cast<std::size_t>(s) + 1;
  }
  cum_.assign(total, 0);
  reset_all();
}

void ModelSet::reset_all() {
  for (std::size_t i = 0; i < size(); ++i) (*this)[i].reset();
}

// ---- encoder ----

void Encoder::send_bit(int bit) {
  bits_.put(bit);
  for (; opposite_bits_ > 0; --opposite_bits_) bits_.put(!bit);
}

void Encoder::code(std::uint32_t upper, std::uint32_t lower, std::uint32_t total) {
  const std::uint32_t length = high_ - low_ + 1;
  high_ = low_ - 1 + (length * upper) / total;
  low_ += (length * lower) / total;
  for (;;) {
    if (high_ < kQ2) {
      send_bit(0);
    } else if (low_ >= kQ2) {
      send_bit(1);
      low_ -= kQ2;
      high_ -= kQ2;
    } else if (low_ >= kQ1 && high_ < kQ3) {
      ++opposite_bits_;
      low_ -= kQ1;
      high_ -= kQ1;
    } else {
      break;
    }
    low_ = 2 * low_;
    high_ = 2 * high_ + 1;
  }
}

void Encoder::encode(ModelRef model, int symbol) {
  const std::uint16_t* cum = model.cumulative();
  if (track_ideal_) ideal_bits_ += std::log2(static_cast<double>(cum[0]) / (cum[symbol] - cum[symbol + 1]));
  code(cum[symbol], cum[symbol + 1], cum[0]);
  model.update(symbol);
}

void Encoder::encode_uniform_byte(std::uint8_t v) {
  // Descending table of the uniform model: cum[i] = 256 − i.
  if (track_ideal_) ideal_bits_ += 8;
  code(256u - v, 255u - v, 256u);
}

void Encoder::end_frame() {
  ++opposite_bits_;
  send_bit(low_ < kQ1 ? 0 : 1);
  low_ = 0;
  high_ = kTop;
  opposite_bits_ = 0;
  ++frames_;
}

// ---- decoder ----

void Decoder::begin_frame() {
  frame_start_ = bits_.logical();
  shifts_ = 0;
  value_ = 0;
  for (int i = 0; i < 16; ++i) value_ = 2 * value_ + static_cast<std::uint32_t>(bits_.get());
  low_ = 0;
  high_ = kTop;
}

void Decoder::narrow(std::uint32_t upper, std::uint32_t lower, std::uint32_t total, std::uint32_t length) {
  high_ = low_ - 1 + (length * upper) / total;
  low_ += (length * lower) / total;
  for (;;) {
    if (high_ < kQ2) {
    } else if (low_ >= kQ2) {
      value_ -= kQ2;
      low_ -= kQ2;
      high_ -= kQ2;
    } else if (low_ >= kQ1 && high_ < kQ3) {
      value_ -= kQ1;
      low_ -= kQ1;
      high_ -= kQ1;
    } else {
      break;
    }
    low_ = 2 * low_;
    high_ = 2 * high_ + 1;
    value_ = 2 * value_ + static_cast<std::uint32_t>(bits_.get());
    ++shifts_;
  }
}

int Decoder::decode(ModelRef model) {
  const std::uint16_t* cum = model.cumulative();
  const std::uint32_t length = high_ - low_ + 1;
  // low ≤ value ≤ high holds for any input bits, so 0 ≤ c < total and the search stops by cum[symbols] = 0.
  const std::uint32_t c = ((value_ - low_ + 1) * cum[0] - 1) / length;
  int index = 1;
  while (cum[index] > c) ++index;
  narrow(cum[index - 1], cum[index], cum[0], length);
  model.update(index - 1);
  return index - 1;
}

std::uint8_t Decoder::decode_uniform_byte() {
  const std::uint32_t length = high_ - low_ + 1;
  const std::uint32_t c = ((value_ - low_ + 1) * 256u - 1) / length;  // = 255 − v
  const std::uint32_t v = 255u - c;
  narrow(256u - v, 255u - v, 256u, length);
  return static_cast<std::uint8_t>(v);
}

void Decoder::end_frame() {
  // The encoder's frame is its renormalisation shifts plus the 2 bits of its flush.
  bits_.rewind_to(frame_start_ + shifts_ + 2);
}

}  // namespace bap::fba
