#pragma once
// The integers the quant-* peers code: mpeg4's closed-loop quantised row differences (same units,
// same step, same quantiser: codecs/mpeg4), laid out column-major, int16 when every difference
// fits and int32 otherwise. QuantCodec does the container; each peer supplies the lossless back end.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "codecs/codec.h"
#include "codecs/peers/container.h"

namespace bap::peers {

struct QuantizedColumns {
  Header header;                // everything but magic, variant and payload size
  std::vector<std::byte> raw;   // (n − 1) × m integers, column-major, header.width bytes each
};

// Throws UsageError for a step outside 1..65535, InputError for values the units cannot hold.
QuantizedColumns quantize_columns(const Motion& m, int step);
// out(t, c) from the intra row and the differences: bit-identical to mpeg4::closed_loop_reference.
void reconstruct(const Header& h, std::span<const std::byte> raw, MotionMatrix& out);

class QuantCodec : public Codec {
 public:
  QuantCodec(std::string name, std::uint32_t magic, int step) : name_(std::move(name)), magic_(magic), step_(step) {}
  std::string name() const override { return name_; }
  Encoded encode(const Motion& m) const override;
  StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file) const override;
  void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const override;

 protected:
  int step() const { return step_; }
  // The back end: compress `raw`; give the variant byte it records; decompress exactly h.raw_bytes
  // into raw_out (already that size) or throw InputError naming `file` and the payload's offset.
  virtual std::vector<std::byte> compress(std::span<const std::byte> raw, int width) const = 0;
  virtual std::uint8_t variant() const { return 0; }
  virtual void decompress(const Header& h, std::span<const std::byte> payload, std::span<std::byte> raw_out,
                          const std::string& file) const = 0;
  // Raw bytes one payload byte can give at best (see parse_header); 0 = only kMaxCells bounds it.
  virtual std::uint64_t max_raw_per_payload_byte() const = 0;
  Header parse(std::span<const std::byte> bytes, const std::string& file) const;

 private:
  std::string name_;
  std::uint32_t magic_;
  int step_;
};

// Option parsing shared by the peers: throws UsageError naming the codec and the option.
// The step grid every quantised peer sweeps: 1..16384 doubling (reduced: 4, 16, ..., 16384).
// The quantiser step every quant-* peer takes, and its frontier sweep.
OptionSpec step_option();
SweepDimension step_sweep();

}  // namespace bap::peers
