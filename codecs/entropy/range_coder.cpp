#include "codecs/entropy/range_coder.h"

#include <fmt/format.h>

#include <bit>
#include <cmath>

#include "base/error.h"

namespace bap::rc {
namespace {
constexpr std::uint32_t kRenormBelow = 1u << 24;
}

// ---- models ----

int ModelRef::find(std::uint32_t target, std::uint32_t& start) const {
  int pos = 0;
  std::uint32_t below = 0;
  for (int step = top_bit_; step > 0; step >>= 1) {
    const int next = pos + step;
    if (next <= symbols_ && below + tree_[next] <= target) {
      pos = next;
      below += tree_[next];
    }
  }
  start = below;
  return pos;
}

void ModelRef::rebuild() {
  for (int i = 1; i <= symbols_; ++i) tree_[i] = freq_[i - 1];
  for (int i = 1; i <= symbols_; ++i) {
    const int j = i + (i & -i);
    if (j <= symbols_) tree_[j] = static_cast<std::uint16_t>(tree_[j] + tree_[i]);
  }
}

void ModelRef::reset() {
  for (int i = 0; i < symbols_; ++i) freq_[i] = 1;
  tree_[0] = 0;
  rebuild();
}

void ModelRef::update(int s) {
  if (total() >= kMaxTotal) {
    for (int i = 0; i < symbols_; ++i) freq_[i] = static_cast<std::uint16_t>((freq_[i] + 1) / 2);
    rebuild();
  }
  ++freq_[s];
  for (int i = s + 1; i <= symbols_; i += i & -i) ++tree_[i];
}

ModelSet::ModelSet(std::span<const int> symbols_per_model) {
  std::size_t total = 0;
  for (int s : symbols_per_model) {
    if (s < 2 || s > kMaxSymbols)
      throw UsageError(fmt::format("range-coder model alphabet of {} symbols is outside 2..{}", s, kMaxSymbols));
    offset_.push_back(static_cast<std::uint32_t>(total));
    symbols_.push_back(s);
    top_bit_.push_back(static_cast<int>(std::bit_floor(static_cast<unsigned>(s))));
    total += 2 * static_cast<std::size_t>(s) + 1;
  }
  store_.assign(total, 0);
  reset_all();
}

void ModelSet::reset_all() {
  for (std::size_t i = 0; i < size(); ++i) (*this)[i].reset();
}

// ---- encoder ----

void Encoder::shift_low() {
  if (static_cast<std::uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const auto carry = static_cast<std::uint8_t>(low_ >> 32);
    std::uint8_t temp = cache_;
    do {
      if (!first_byte_) out_.push_back(static_cast<std::byte>(static_cast<std::uint8_t>(temp + carry)));
      first_byte_ = false;
      temp = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<std::uint8_t>(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void Encoder::normalize() {
  while (range_ < kRenormBelow) {
    range_ <<= 8;
    shift_low();
  }
}

void Encoder::code(std::uint32_t start, std::uint32_t freq, std::uint32_t total) {
  const std::uint32_t r = range_ / total;
  low_ += static_cast<std::uint64_t>(start) * r;
  range_ = r * freq;
  normalize();
}

void Encoder::encode(ModelRef model, int symbol) {
  const std::uint32_t total = model.total(), freq = model.frequency(symbol);
  if (track_ideal_) ideal_bits_ += std::log2(static_cast<double>(total) / freq);
  code(model.prefix(symbol), freq, total);
  model.update(symbol);
}

void Encoder::encode_raw16(std::uint16_t v) {
  if (track_ideal_) ideal_bits_ += 16;
  range_ >>= 16;
  low_ += static_cast<std::uint64_t>(v) * range_;
  normalize();
}

std::vector<std::byte> Encoder::finish() {
  for (int i = 0; i < 5; ++i) shift_low();
  low_ = 0;
  range_ = 0xFFFFFFFFu;
  cache_ = 0;
  cache_size_ = 1;
  first_byte_ = true;
  return std::move(out_);
}

// ---- decoder ----

Decoder::Decoder(std::span<const std::byte> segment, const std::string& file, std::size_t base_offset)
    : data_(reinterpret_cast<const std::uint8_t*>(segment.data())), size_(segment.size()), file_(file),
      base_(base_offset) {
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
}

void Decoder::past_end() const {
  throw InputError::at_byte(file_, base_ + size_, "range-coded symbol stream runs past its end");
}

void Decoder::normalize() {
  while (range_ < kRenormBelow) {
    code_ = (code_ << 8) | next_byte();
    range_ <<= 8;
  }
}

int Decoder::decode(ModelRef model) {
  const std::uint32_t total = model.total();
  const std::uint32_t r = range_ / total;
  std::uint32_t target = code_ / r;
  if (target >= total) target = total - 1;  // only a corrupt stream gets here
  std::uint32_t start = 0;
  const int s = model.find(target, start);
  code_ -= start * r;
  range_ = r * model.frequency(s);
  normalize();
  model.update(s);
  return s;
}

std::uint16_t Decoder::decode_raw16() {
  range_ >>= 16;
  std::uint32_t v = code_ / range_;
  if (v > 0xFFFFu) v = 0xFFFFu;
  code_ -= v * range_;
  normalize();
  return static_cast<std::uint16_t>(v);
}

void Decoder::finish() const {
  if (pos_ > size_) past_end();
  if (pos_ != size_)
    throw InputError::at_byte(file_, base_ + pos_, "unexpected data after the end of the range-coded segment");
}

}  // namespace bap::rc
