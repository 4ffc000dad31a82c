#pragma once
// The paper's MPEG-4-style baseline: BAP units (1e-5 rad), closed-loop row-difference prediction
// (an I-frame, then P-frames against the reconstructed previous frame), MPEG-4's quantizer, and
// the FBA adaptive arithmetic coder (codecs/entropy). Container: codecs/mpeg4/FORMAT.md.
#include <array>
#include <memory>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "codecs/codec.h"
#include "codecs/motion/motion.h"

namespace bap::mpeg4 {

// MPEG-4's 5-bit bap_pred_scale table: a column's step is BQP × kBapPredScale[index].
inline constexpr std::array<int, 32> kBapPredScale = {0,  1,  2,  3,  5,  7,  9,  11, 14,  17,  20,
                                                      23, 27, 31, 35, 39, 43, 47, 52, 57,  62,  67,
                                                      72, 77, 82, 88, 94, 100, 106, 113, 120, 127};
inline constexpr double kAngleUnitRad = 1e-5;  // one BAP unit of rotation
inline constexpr int kMaxStep = 65535;

enum class Backend : std::uint8_t { fba = 0, range = 1 };

struct Params {
  int step = 16;                     // uniform quantizer step in BAP units, used when bqp == 0
  int bqp = 0;                       // 1..31: step_c = bqp × kBapPredScale[scale_index_c]
  std::vector<int> scale_index;      // one per column, or one for all; empty = index 1 (scale 1)
  int iframe_interval = 0;           // K: an I-frame every K frames; 0 = only the first
  double translation_unit = 1e-5;    // integer unit of root translations, in ASF length units
  Backend backend = Backend::fba;    // fba = "mpeg4", range = "mpeg4-fast"
};

// Checks the parameters (throws UsageError) and gives each column's step.
std::vector<int> column_steps(const Params& p, std::size_t columns);

// The quantized motion the coders see, all in integer units, row-major n × m.
struct Quantized {
  Eigen::Index frames = 0, dofs = 0;
  std::vector<int> steps;                  // per column
  std::vector<std::uint8_t> rotation;      // per column: 1 = angle (1e-5 rad), 0 = translation
  std::vector<std::int32_t> units;         // the input, rounded to units
  std::vector<std::int32_t> residual;      // Q per value; 0 on I-frame rows
  std::vector<std::int32_t> recon;         // closed-loop reconstruction in units
  std::size_t segments = 1;
  int iframe_interval = 0;
  bool is_iframe(Eigen::Index t) const { return iframe_interval == 0 ? t == 0 : t % iframe_interval == 0; }
};

// Units, closed-loop prediction and quantization. Throws InputError naming m.source for NaN,
// infinities or values too large for the units, UsageError for bad parameters.
Quantized quantize(const Motion& m, const Params& p);
// What decode(encode(X)) gives exactly: the closed-loop dequantized X.
MotionMatrix closed_loop_reference(const Motion& m, const Params& p);

struct CodingStats {
  std::size_t symbols = 0;            // residuals coded (P-frame rows × m)
  std::size_t escapes = 0;            // residuals outside their column's alphabet, sent raw
  double ideal_adaptive_bits = 0;     // Σ −log2 p of every coded symbol under its adaptive model
  double order0_bits = 0;             // Σ over columns of N_c·H_c (static per-column order-0 code)
  double order0_bits_pooled = 0;      // N·H of all residuals pooled in one alphabet
  std::size_t max_alphabet = 0;       // largest column alphabet, escape included
};

Encoded encode(const Motion& m, const Params& p, CodingStats* stats = nullptr);
// Reads and checks the header (sizes, checksum) without decoding.
StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file);
// Decodes into out (frames × dofs, see probe); allocates only the models, once per call.
void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file);
// Single poses: each decoded from the last I-frame at or before it (checked once, when opened).
std::unique_ptr<PoseSampler> open_sampler(std::span<const std::byte> bytes, const std::string& file);
// Bytes of the models and tables the decoder reads and writes, from the header.
std::size_t decode_working_bytes(std::span<const std::byte> bytes, const std::string& file);

// The magic numbers of the two variants ("MP41", "MF41").
inline constexpr std::uint32_t kMagicFba = 0x3134504du;
inline constexpr std::uint32_t kMagicRange = 0x3134464du;

}  // namespace bap::mpeg4
