// Decoding: per segment, the intra row, then P-frames through the entropy decoder.
#include <fmt/format.h>

#include <cstring>

#include "base/error.h"
#include "codecs/entropy/fba_coder.h"
#include "codecs/entropy/range_coder.h"
#include "codecs/mpeg4/impl/container.h"
#include "codecs/mpeg4/impl/decode_loop.h"
#include "codecs/mpeg4/impl/units.h"
#include "codecs/mpeg4/mpeg4.h"

namespace bap::mpeg4 {
namespace {

struct FbaDecoder {
  fba::ModelSet& models;
  fba::Decoder dec;
  void begin_frame() { dec.begin_frame(); }
  int symbol(std::size_t c) { return dec.decode(models[c]); }
  std::uint32_t raw() {
    std::uint32_t z = 0;
    for (int i = 0; i < 4; ++i) z = (z << 8) | dec.decode_uniform_byte();
    return z;
  }
  void end_frame() { dec.end_frame(); }
  void finish() { dec.finish(); }
};

struct RangeDecoder {
  rc::ModelSet& models;
  rc::Decoder dec;
  void begin_frame() {}
  int symbol(std::size_t c) { return dec.decode(models[c]); }
  std::uint32_t raw() {
    const std::uint32_t hi = dec.decode_raw16();
    return (hi << 16) | dec.decode_raw16();
  }
  void end_frame() {}
  void finish() { dec.finish(); }
};

// The timed decoder: plain entropy decoders, no tallies.
struct Plain {
  FbaDecoder fba(fba::ModelSet& models, fba::Decoder dec) { return {models, std::move(dec)}; }
  RangeDecoder range(rc::ModelSet& models, rc::Decoder dec) { return {models, std::move(dec)}; }
  void intra_row(std::size_t) {}
  void models_reset() {}
  void p_frame(std::size_t) {}
};

// Poses from the last I-frame: the segment holding t is decoded from its intra row through t
// (its models reset there), into the rows of a whole-stream scratch matrix.
class SegmentSampler final : public PoseSampler {
 public:
  SegmentSampler(std::span<const std::byte> bytes, const std::string& file)
      : bytes_(bytes), file_(file), h_(impl::parse_header(bytes, file)), state_(h_), scratch_(h_.frames, h_.dofs) {
    impl::decode_stream(bytes_, h_, scratch_, file_, plain_);  // every check a decode makes, once
  }
  Eigen::Index frames() const override { return scratch_.rows(); }
  Eigen::Index dofs() const override { return scratch_.cols(); }
  void sample(Eigen::Index t, std::span<float> pose) override {
    check_sample_args(t, pose, frames(), dofs());
    const auto frame = static_cast<std::uint32_t>(t);
    const std::uint32_t s = h_.iframe_interval ? frame / h_.iframe_interval : 0;
    impl::decode_one_segment(bytes_, h_, s, frame + 1, state_, scratch_, file_, plain_);
    std::copy_n(scratch_.row(t).data(), scratch_.cols(), pose.data());
  }

 private:
  std::span<const std::byte> bytes_;
  std::string file_;
  impl::Header h_;
  impl::DecodeState state_;
  MotionMatrix scratch_;
  Plain plain_;
};

}  // namespace

std::unique_ptr<PoseSampler> open_sampler(std::span<const std::byte> bytes, const std::string& file) {
  return std::make_unique<SegmentSampler>(bytes, file);
}

StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file) {
  const impl::Header h = impl::parse_header(bytes, file);
  StreamInfo info;
  info.codec = impl::codec_name_of(h.backend);
  info.frames = h.frames;
  info.dofs = h.dofs;
  info.fps = h.fps;
  info.skeleton_hash = h.skeleton_hash;
  return info;
}

std::size_t decode_working_bytes(std::span<const std::byte> bytes, const std::string& file) {
  const impl::Header h = impl::parse_header(bytes, file);
  std::size_t models = 0;
  for (std::uint16_t size : h.range_size) {
    const std::size_t symbols = std::size_t{size} + 1;
    models += h.backend == Backend::fba ? (symbols + 1) * 2   // descending cumulative table, u16
                                        : (2 * symbols + 1) * 2;  // frequencies + Fenwick tree, u16
  }
  // Per column: the reconstruction (i64), step, min, escape (i32) and unit factor (f64).
  return models + std::size_t{h.dofs} * (8 + 4 + 4 + 4 + 8);
}

void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) {
  const impl::Header h = impl::parse_header(bytes, file);
  Plain plain;
  impl::decode_stream(bytes, h, out, file, plain);
}

}  // namespace bap::mpeg4
