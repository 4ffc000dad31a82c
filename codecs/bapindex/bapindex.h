#pragma once
// BAP-Indexing (sec. 3): X is sent as its first row I plus the row differences d; d is cut into
// segments of nd rows, the first FDF columns stay float32, the rest become b-bit indices into a
// per-segment table of 2^b floats built from equal-frequency buckets (sec. 3.1) averaged by
// skeleton level (eq. 1). Decoding is one table lookup and an add. File layout: FORMAT.md.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "codecs/bapindex/size_model.h"
#include "codecs/codec.h"
#include "codecs/motion/motion.h"

namespace bap::bapindex {

inline constexpr const char* kName = "bapindex";  // the registry name, in messages

inline constexpr std::uint32_t kMagic = 0x31494142u;  // "BAI1", little-endian
inline constexpr std::uint16_t kVersion = 2;  // 1 (XXH32 trailer, no column order) is still read
inline constexpr int kMinBits = 1, kMaxBits = 16;
// Header sanity limits, checked before anything is allocated: a segment's row count is 24 bits.
inline constexpr std::size_t kMaxFrames = std::size_t{1} << 24;
inline constexpr std::size_t kMaxDofs = 4096;
inline constexpr double kMaxAlpha = 100.0;

// How a bucket becomes its table entry (sec. 3.2).
enum class TableMode : std::uint8_t {
  selective = 0,  // α → ∞: mean of the bucket's values whose level is the smallest present
  mean = 1,       // plain mean of the bucket
  weighted = 2,   // eq. 1: mean weighted by 1/level^α
};
const char* table_mode_name(TableMode m);
TableMode parse_table_mode(const std::string& s);  // throws UsageError

// Which columns the first FDF are: `file` takes them in ASF file order (the paper's "first FDF
// columns"); `level` sorts the columns by level, stable, root first, and stores that order.
enum class FdfOrder : std::uint8_t { file, level };
// The stream's column order for a motion: order[j] = the motion column stream column j carries.
std::vector<std::uint16_t> column_order(const Motion& m, FdfOrder o);

// The decoder loop (impl/decode_kernels.h): all give bit-identical X̂. avx2/avx512 exist in x86-64
// builds, neon in aarch64 builds.
enum class DecoderPath : std::uint8_t { automatic, scalar, avx2, avx512, neon };
const char* decoder_path_name(DecoderPath p);
DecoderPath parse_decoder_path(const std::string& s);  // throws UsageError
std::vector<std::string> decoder_path_names();          // the loops this build has, scalar first
bool decoder_path_supported(DecoderPath p);            // this CPU runs it
DecoderPath resolve_decoder_path(DecoderPath p);       // auto → the widest supported; UsageError if unsupported
struct DecodeOptions {
  DecoderPath path = DecoderPath::automatic;
  bool verify = true;  // check the trailer checksum (off only to time the loop alone)
};

struct Params {
  int fdf = 0;   // float columns [0, FDF)
  int bits = 8;  // b, 1..16
  int nd = 0;    // rows of d per segment; 0 = n − 1 (all of d in one segment)
  TableMode lut = TableMode::selective;
  double alpha = 1.0;      // eq. 1 exponent, used by TableMode::weighted
  double rqt = 10000.0;    // resolution term M: values are scaled by M and rounded before bucketing
  bool closed_loop = false;  // choose indices against the reconstructed previous row (not in the paper)
  bool unwrap = false;       // unwrap Euler angles across ±180° before differencing (not in the paper)
  bool pack = false;         // bit-packed indices instead of ⌈b/8⌉ bytes each
  FdfOrder fdf_order = FdfOrder::file;
  DecodeOptions decode{};    // decode side: loop and checksum (not stored in the stream)
  std::string describe() const;  // "FDF=6 b=8 nd=n-1 lut=selective"
};

// Throws UsageError for an impossible QCP (FDF > m, nd < 0, b outside 1..16, rqt or alpha out of range).
void validate(const Params& p, std::size_t m);
// The codec's options, declared once (the registry entry, `bapbench codecs` and the CLI read them).
const std::vector<OptionSpec>& option_specs();
Params params_from(const OptionValues& options);
// params_from over option_specs(): unknown names and bad values throw UsageError.
Params parse_options(const CodecOptions& opt);
Shape shape_of(const Params& p, std::size_t n, std::size_t m);

// Throws UsageError on an impossible QCP, InputError (naming m.source) on non-finite values.
Encoded encode(const Motion& m, const Params& p);
// The motion with its columns (X and column info) in stream order: column j = m's column order[j].
Motion motion_in_order(const Motion& m, const std::vector<std::uint16_t>& order);

// What the fixed header says; every field checked against the file length and the checksum.
struct Header {
  std::uint16_t version = 0;
  std::uint32_t n = 0, m = 0, fdf = 0, nd = 0;  // nd as stored (≥ 1)
  int bits = 0;
  TableMode lut = TableMode::selective;
  bool closed_loop = false, unwrap = false, pack = false;
  bool ordered = false;          // a column order follows I (FdfOrder::level)
  std::size_t order_offset = 0;  // its byte offset: m × u16, validated as a permutation of 0..m−1
  std::uint64_t skeleton_hash = 0;
  double fps = 0, rqt = 0, alpha = 0;
  Shape shape() const;
};
// Throws InputError{file, byte offset, reason} for a bad magic or version, absurd n/m/b, a size that
// does not match the header, a column order that is not a permutation, or a checksum mismatch
// (`verify` = false skips only the checksum).
Header read_header(std::span<const std::byte> bytes, const std::string& file, bool verify = true);
StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file);

// X̂ into X (n × m, preallocated). Allocates nothing. Throws InputError on corrupt input,
// UsageError when X has the wrong shape.
void decode(std::span<const std::byte> bytes, MotionMatrix& X, const std::string& file, const DecodeOptions& o = {});
// "d only": the (n − 1) × m row differences d̂, for callers that integrate themselves.
void decode_d(std::span<const std::byte> bytes, MotionMatrix& d, const std::string& file);

// Single poses, from the first row: X̂ row t is I plus the differences through t, so a pose costs
// the segments up to t's (checked once, checksum included, when opened).
std::unique_ptr<PoseSampler> open_sampler(std::span<const std::byte> bytes, const std::string& file,
                                          const DecodeOptions& o = {});

// The decoder's working set besides input and output: the current segment's table, 4·2^b bytes.
std::size_t decode_working_bytes(std::span<const std::byte> bytes);

}  // namespace bap::bapindex
