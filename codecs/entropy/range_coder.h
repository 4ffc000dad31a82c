#pragma once
// A modern back end for the same symbols: a 32-bit carry-propagating range coder (the LZMA scheme)
// over adaptive models kept in Fenwick trees, so the symbol lookup and the update are O(log n)
// instead of FBA's linear scans. The models adapt exactly like FBA's (start at all ones, +1 per
// symbol, halve with (f+1)/2 at 16383), so sizes stay comparable and only the machinery differs.
// One flush per segment, not per frame.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace bap::rc {

inline constexpr std::uint32_t kMaxTotal = 16383;
inline constexpr int kMaxSymbols = 8192;

// A view over one adaptive model: `freq` (n entries) and the Fenwick tree `tree` (n+1 entries, 1-based).
class ModelRef {
 public:
  ModelRef(std::uint16_t* freq, std::uint16_t* tree, int symbols, int top_bit)
      : freq_(freq), tree_(tree), symbols_(symbols), top_bit_(top_bit) {}
  int symbols() const { return symbols_; }
  std::uint32_t total() const { return total_prefix(symbols_); }
  std::uint32_t frequency(int s) const { return freq_[s]; }
  std::uint32_t prefix(int s) const { return total_prefix(s); }  // Σ f[0..s)
  // The symbol whose range holds `target` (< total), and that range's start.
  int find(std::uint32_t target, std::uint32_t& start) const;
  void reset();
  void update(int s);

 private:
  std::uint32_t total_prefix(int s) const {
    std::uint32_t sum = 0;
    for (int i = s; i > 0; i -= i & -i) sum += tree_[i];
    return sum;
  }
  void rebuild();
  std::uint16_t* freq_;
  std::uint16_t* tree_;
  int symbols_;
  int top_bit_;  // the largest power of two ≤ symbols
};

class ModelSet {
 public:
  ModelSet() = default;
  explicit ModelSet(std::span<const int> symbols_per_model);  // throws UsageError outside 2..kMaxSymbols
  std::size_t size() const { return symbols_.size(); }
  ModelRef operator[](std::size_t i) {
    return {store_.data() + offset_[i], store_.data() + offset_[i] + symbols_[i], symbols_[i], top_bit_[i]};
  }
  void reset_all();
  std::size_t table_bytes() const { return store_.size() * sizeof(std::uint16_t); }

 private:
  std::vector<std::uint16_t> store_;
  std::vector<std::uint32_t> offset_;
  std::vector<int> symbols_, top_bit_;
};

class Encoder {
 public:
  // track_ideal_bits: also sum −log2 p per symbol (a log2 each), for reports; off in timed encodes.
  explicit Encoder(bool track_ideal_bits = false) : track_ideal_(track_ideal_bits) {}
  void encode(ModelRef model, int symbol);  // codes then updates
  void encode_raw16(std::uint16_t v);       // 16 bits at even odds, for escaped raw values
  std::vector<std::byte> finish();          // flushes; the encoder is then empty
  double ideal_bits() const { return ideal_bits_; }

 private:
  void code(std::uint32_t start, std::uint32_t freq, std::uint32_t total);
  void code_pow2(std::uint32_t start, int total_bits);
  void normalize();
  void shift_low();
  std::vector<std::byte> out_;
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
  bool first_byte_ = true;  // the scheme's first output byte is always 0 and is not stored
  bool track_ideal_;
  double ideal_bits_ = 0;
};

// Throws InputError naming `file` and the byte offset when the stream runs past its end.
class Decoder {
 public:
  Decoder(std::span<const std::byte> segment, const std::string& file, std::size_t base_offset);
  int decode(ModelRef model);
  std::uint16_t decode_raw16();
  // Checks the stream ended exactly where the encoder's flush did.
  void finish() const;

 private:
  std::uint8_t next_byte() {
    if (pos_ < size_) return data_[pos_++];
    if (++pos_ > size_ + 8) past_end();
    return 0;
  }
  void normalize();
  [[noreturn]] void past_end() const;
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
  const std::string& file_;
  std::size_t base_;
  std::uint32_t range_ = 0xFFFFFFFFu, code_ = 0;
};

}  // namespace bap::rc
