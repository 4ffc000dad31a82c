#pragma once
// The interface every codec implements, and the registry the CLI, runner and profiler iterate over.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "codecs/motion/motion.h"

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
};

// Options as the CLI gives them (`--fdf 6` → {"fdf","6"}); each codec parses and validates its own.
using CodecOptions = std::map<std::string, std::string>;

class Codec {
 public:
  virtual ~Codec() = default;
  virtual std::string name() const = 0;
  // A one-line description of the configured parameters, for reports ("FDF=6 b=8 nd=135 lut=selective").
  virtual std::string describe() const = 0;
  virtual Encoded encode(const Motion& m) const = 0;
  // Throws InputError (naming `file` and the byte offset) on any corrupt or truncated input.
  virtual StreamInfo probe(std::span<const std::byte> bytes, const std::string& file) const = 0;
  // Decodes into out.X, which must already be frames × dofs (see probe): the hot path allocates nothing.
  virtual void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const = 0;
  // Bytes the decoder reads and writes besides its input and output (tables, models), for the bus model.
  virtual std::size_t decode_working_bytes(std::span<const std::byte> bytes) const { (void)bytes; return 0; }
  // Codec-specific lines `bapbench encode` prints after the size (e.g. the entropy of the residuals).
  // Kept out of encode() so that timed encodes do not pay for the statistics.
  virtual std::vector<std::string> encode_report(const Motion& m) const { (void)m; return {}; }
};

// One option a codec takes, for `bapbench codecs` and --help ("step", "INT", "16", "quantiser step in units").
struct OptionDoc {
  std::string name, type, default_value, help;
};

struct CodecEntry {
  std::string name;
  std::string summary;
  std::string extension;  // ".bai", ".m4b"
  std::uint32_t magic;    // the first four bytes of its streams, for `decode` to pick the codec
  std::function<std::unique_ptr<Codec>(const CodecOptions&)> create;  // throws UsageError
  std::vector<OptionDoc> options = {};  // every option `create` accepts
  // The knob settings `bapbench frontier` sweeps; `reduced` is the coarser grid the main job runs.
  // Empty: the codec is not swept.
  std::function<std::vector<CodecOptions>(bool reduced)> frontier_grid = {};
};

const std::vector<CodecEntry>& codec_registry();
const CodecEntry& find_codec(const std::string& name);  // throws UsageError listing the known names
// The codec whose magic the stream starts with; throws InputError when none matches.
const CodecEntry& codec_for_stream(std::span<const std::byte> bytes, const std::string& file);

// Decodes a whole stream into a fresh Motion carrying `skeleton` (hash checked; throws InputError on mismatch).
// `options` go to the stream's codec (e.g. bapindex's decoder=).
Motion decode_motion(std::span<const std::byte> bytes, const std::string& file, const Skeleton& skeleton,
                     const LevelMap& levels = {}, const CodecOptions& options = {});

}  // namespace bap
