#pragma once
// The interface every codec implements, and the registry the CLI, runner and profiler iterate over.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "base/decode_traffic.h"
#include "codecs/common/option_spec.h"
#include "base/error.h"
#include "codecs/motion/motion.h"
#include "codecs/study/study.h"

namespace bap {

// Where the bytes of an encoded stream go. The size models and the bus model read this.
struct SizeBreakdown {
  std::size_t header = 0;         // fixed header, column layout, I (first row)
  std::size_t tables = 0;         // lookup tables / model ranges
  std::size_t float_columns = 0;  // verbatim float32 data (BAP-Indexing's FDF columns)
  std::size_t payload = 0;        // indices or arithmetic-coded bits
  std::size_t trailer = 0;        // checksum
  std::size_t total() const { return header + tables + float_columns + payload + trailer; }
};

struct Encoded {
  std::string codec;
  std::vector<std::byte> bytes;
  SizeBreakdown size;
};

// What a stream's header says, read without decoding, so callers can preallocate.
struct StreamInfo {
  std::string codec;
  Eigen::Index frames = 0;
  Eigen::Index dofs = 0;
  double fps = 0;
  std::uint64_t skeleton_hash = 0;  // Skeleton::layout_hash() of the encoded motion
  // Skeleton::geometry_hash() of the skeleton a bound was verified on (the bounded codecs); 0: the
  // stream carries angles only, and any skeleton of its layout decodes it.
  std::uint64_t geometry_hash = 0;
  std::size_t geometry_hash_at = 0;  // its byte offset, for the error
  // With a geometry hash: each bone's record (length, fingerprint) in bone order, so that a mismatch can
  // name the first bone that differs; record i is at byte bones_at + bone_record_bytes·i.
  std::vector<BoneGeometry> bones{};  // (an initializer: codecs brace-initialize StreamInfo)
  std::size_t bones_at = 0;
  std::size_t bone_record_bytes = 0;
};

// What decode_motion may accept beyond a matching layout, and what it says about it.
struct DecodeCheck {
  bool retarget = false;  // decode onto another geometry anyway (the bound then no longer holds)
  std::string warning;    // set when a retarget happened
};

// Single poses of one stream, for players and engines that need the pose at a time, not a clip.
// Opened once (every check decode makes, checksum included), then sampled at any frame index.
class PoseSampler {
 public:
  virtual ~PoseSampler() = default;
  virtual Eigen::Index frames() const = 0;
  virtual Eigen::Index dofs() const = 0;
  // Writes frame t into pose (dofs() floats), bit for bit the row t of a full decode.
  // Throws UsageError when t is outside [0, frames()) or pose has the wrong size.
  virtual void sample(Eigen::Index t, std::span<float> pose) = 0;
};

class Codec {
 public:
  virtual ~Codec() = default;
  virtual std::string name() const = 0;
  // A one-line description of the configured parameters, for reports ("FDF=6 b=8 nd=135 lut=selective").
  virtual std::string describe() const = 0;
  virtual Encoded encode(const Motion& m) const = 0;
  // Throws InputError (naming `file` and the byte offset) on any corrupt or truncated input.
  virtual StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file) const = 0;
  // Decodes into out.X, which must already be frames × dofs (see stream_info): the hot path allocates nothing.
  virtual void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const = 0;
  // Bytes the decoder reads and writes besides its input and output (tables, models), for the bus model.
  virtual std::size_t decode_working_bytes(std::span<const std::byte> bytes) const { (void)bytes; return 0; }
  // Codec-specific lines `bapbench encode` prints after the size (e.g. the entropy of the residuals).
  // Kept out of encode() so that timed encodes do not pay for the statistics.
  virtual std::vector<std::string> encode_report(const Motion& m) const { (void)m; return {}; }
  // Opens `bytes` (which must outlive the sampler) for single poses. The default, for a codec that
  // cannot do better, decodes the whole stream for every pose: O(n) per sample.
  virtual std::unique_ptr<PoseSampler> sampler(std::span<const std::byte> bytes, const std::string& file) const;
  // What one sample costs, in words, for `bapbench codecs` and the frontier ("O(n): ...").
  virtual std::string sample_cost() const { return "O(n): the whole stream is decoded for each pose"; }
};

// Throws UsageError unless 0 ≤ t < frames and pose holds dofs floats (every sampler checks this first).
inline void check_sample_args(Eigen::Index t, std::span<float> pose, Eigen::Index frames, Eigen::Index dofs) {
  if (t < 0 || t >= frames)
    throw UsageError("sample: frame " + std::to_string(t) + " is outside [0, " + std::to_string(frames) + ")");
  if (static_cast<Eigen::Index>(pose.size()) != dofs)
    throw UsageError("sample: pose holds " + std::to_string(pose.size()) + " floats, the stream " +
                     std::to_string(dofs) + " dofs");
}

// The default sampler: a full decode into a scratch matrix, then the row.
class WholeStreamSampler final : public PoseSampler {
 public:
  WholeStreamSampler(const Codec& codec, std::span<const std::byte> bytes, std::string file)
      : codec_(codec), bytes_(bytes), file_(std::move(file)) {
    const StreamInfo info = codec.stream_info(bytes, file_);
    scratch_.resize(info.frames, info.dofs);
  }
  Eigen::Index frames() const override { return scratch_.rows(); }
  Eigen::Index dofs() const override { return scratch_.cols(); }
  void sample(Eigen::Index t, std::span<float> pose) override {
    check_sample_args(t, pose, frames(), dofs());
    codec_.decode(bytes_, scratch_, file_);
    std::copy_n(scratch_.row(t).data(), scratch_.cols(), pose.data());
  }

 private:
  const Codec& codec_;
  std::span<const std::byte> bytes_;
  std::string file_;
  MotionMatrix scratch_;
};

inline std::unique_ptr<PoseSampler> Codec::sampler(std::span<const std::byte> bytes, const std::string& file) const {
  return std::make_unique<WholeStreamSampler>(*this, bytes, file);
}

// A codec's choice of decoder loop (all bit-identical): the loops this build has, and which this CPU runs.
struct DecoderChoice {
  std::vector<std::string> paths;  // compiled for this architecture, scalar first
  // "auto" → the best this CPU runs; a named path → itself, or UsageError when this CPU lacks it.
  std::function<std::string(const std::string& requested)> resolve = {};
  explicit operator bool() const { return static_cast<bool>(resolve); }
};

// What one decode reads and writes, from the codec's counting decoder (an untimed copy of its loop).
// `out` is scratch of the decoded shape.
using TrafficCounter =
    std::function<DecodeTraffic(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file)>;

// One registry row (as lzbench's comp_desc[]): what the codec is, its options, and what it can do.
struct CodecEntry {
  std::string name;
  std::string summary;
  std::string extension;  // ".bai", ".m4b"
  std::uint32_t magic;    // the first four bytes of its streams, for `decode` to pick the codec
  std::vector<OptionSpec> options;  // every option, declared once; create() checks what it is given
  // Builds the codec from checked options; may throw UsageError for what one option cannot say alone.
  std::function<std::unique_ptr<Codec>(const OptionValues&)> build;
  // The knob settings `bapbench frontier` sweeps (over `options`); empty: the codec is not swept.
  std::vector<SweepDimension> frontier_sweep = {};
  // Capabilities; empty when the codec has none.
  DecoderChoice decoder_choice = {};  // its `decoder` option
  TrafficCounter count_traffic = {};  // the bus model's input
  // Its rows of the study (Tables 1–3, Figs. 4–6; codecs/study/study.h); empty: not in the tables.
  std::vector<StudyRow> study_rows = {};
  // The trailer checksum its reader expects over `body` (every byte before the 4-byte trailer), for
  // tools and tests that re-seal crafted streams; empty: checksum32 (XXH32).
  std::function<std::uint32_t(std::span<const std::byte> body)> trailer_checksum = {};
  // A peer wraps another project's library: its name and version, for machine.json and `codecs`.
  bool peer = false;
  std::vector<std::pair<std::string, std::string>> libraries = {};  // {"zstd", "1.5.4 (header)"}
  // The option sets its fuzz seeds are encoded with (tests/fuzz/make_seeds.cpp): every layout its
  // decoder reads, at small sizes.
  std::vector<CodecOptions> seed_options = {{}};

  // Checks `given` against `options` (UsageError naming the option and what is allowed), then builds.
  std::unique_ptr<Codec> create(const CodecOptions& given) const { return build(OptionValues(name, options, given)); }
  // The frontier grid; `reduced` is the coarser grid the main job runs.
  std::vector<CodecOptions> frontier_grid(bool reduced) const { return sweep_grid(frontier_sweep, reduced); }
  const OptionSpec* option(const std::string& option_name) const {
    for (const auto& o : options)
      if (o.name == option_name) return &o;
    return nullptr;
  }
};

const std::vector<CodecEntry>& codec_registry();
const CodecEntry& find_codec(const std::string& name);  // throws UsageError listing the known names
// The codec whose magic the stream starts with; throws InputError when none matches.
const CodecEntry& codec_for_stream(std::span<const std::byte> bytes, const std::string& file);

// The trailer checksum the stream's codec expects over `body` (every byte before the trailer), chosen
// by the magic it starts with: for tools and tests that re-seal crafted streams.
std::uint32_t container_checksum(std::span<const std::byte> body);

// Decodes a whole stream into a fresh Motion carrying `skeleton` (layout hash checked; throws InputError on
// mismatch). A stream that carries a geometry hash is refused on a skeleton of other bone lengths,
// directions or axes unless check->retarget; the error names the first bone that differs. `options` go to the stream's codec (e.g. bapindex's decoder=).
Motion decode_motion(std::span<const std::byte> bytes, const std::string& file, const Skeleton& skeleton,
                     const LevelMap& levels = {}, const CodecOptions& options = {}, DecodeCheck* check = nullptr);

}  // namespace bap
