#pragma once
// bounded-rans: a motion codec with a guaranteed maximum joint error (cm) and a table-walk decoder.
// Per-dof quantiser steps from the skeleton's lever arms, scaled until the measured FK error of the
// exact reconstruction meets the bound; per-column order-1/order-2 prediction; 16-way interleaved
// static rANS with parametric per-column models per segment. Container: codecs/bounded/FORMAT.md.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "codecs/codec.h"
#include "codecs/motion/motion.h"

namespace bap::bounded {

enum class Predictor : std::uint8_t { automatic = 0, order1 = 1, order2 = 2 };
// The symbol decoder's instruction set; every path gives the same bits (automatic: the best this CPU has).
enum class DecodePath : std::uint8_t { automatic, scalar, avx2, avx512, neon };

struct Params {
  double max_error_cm = 0.5;  // guaranteed bound on every joint's distance to the original, every frame
  int nd = 512;               // frames per segment (random access unit, one set of models each)
  Predictor predictor = Predictor::automatic;
  bool verify = true;         // scale the steps until the measured error meets the bound (else bound only)
  DecodePath decoder = DecodePath::automatic;  // what the Codec entry's decode runs
};

// What the encoder chose and measured, for `bapbench encode` and the tests.
struct EncodeReport {
  double bound_scale = 0;       // global step scale the analytic bound allows
  double final_scale = 0;       // the scale written (≥ bound_scale when verified)
  double bound_cm = 0;          // analytic bound at final_scale (≥ measured)
  double measured_max_cm = 0;   // measured max joint error of the written stream (codec FK)
  int search_steps = 0;         // FK evaluations
  std::size_t order2_columns = 0, columns = 0;  // per segment × column predictor choices
  std::size_t escapes = 0;
  double coded_bits = 0;   // the model choices' cost of the residuals (rANS, low bits, escapes)
  double order0_bits = 0;  // Σ over column-segments of the empirical order-0 entropy (free tables)
  bool keep_residuals = false;           // set before encode: fill `residuals`
  std::vector<std::uint32_t> residuals;  // every coded zigzag residual, in decode order (benchmarks)
};

Encoded encode(const Motion& m, const Params& p, EncodeReport* report = nullptr);
// What decode(encode(m)) gives, bit for bit (the encoder verifies this matrix).
MotionMatrix reconstruct(const Motion& m, const Params& p);
StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file);
// UsageError when `path` names an instruction set this CPU lacks.
void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file,
            DecodePath path = DecodePath::automatic);
// Same output, the portable scalar loop (the reference the fast paths are tested against).
void decode_scalar(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file);
DecodePath best_decode_path();
const char* decode_path_name(DecodePath p);  // "auto", "scalar", "avx2", "avx512", "neon"
bool decode_path_supported(DecodePath p);
// What the bounded codecs' entries share: option values (already checked against the declared
// choices), the guarantee's options, `encode` report lines and frontier sweep, and the decoder choice.
Predictor parse_predictor(const std::string& value);
const char* predictor_name(Predictor p);  // "auto", "1", "2"
DecodePath parse_decode_path(const std::string& value);
std::vector<std::string> decode_path_names();  // the loops this build has, scalar first
std::vector<OptionSpec> guarantee_options();  // max-error, predictor, verify-bound
OptionSpec decoder_option(const std::string& help);
std::vector<std::string> guarantee_lines(double target_cm, double measured_cm, double bound_cm, double final_scale,
                                         double bound_scale, int fk_evaluations);
// 0.01..5 cm, three points a decade (reduced: one).
SweepDimension max_error_sweep();
// The guarantee's options and the decoder loop into a codec's Params (max_error_cm, predictor,
// verify, decoder); UsageError, naming `codec`, when this CPU lacks the loop asked for.
template <class Params>
void guarantee_from(const OptionValues& o, const std::string& codec, bool (*supported)(DecodePath), Params& p) {
  p.max_error_cm = o.number("max-error");
  p.predictor = parse_predictor(o.text("predictor"));
  p.verify = o.flag("verify-bound");
  p.decoder = parse_decode_path(o.text("decoder"));
  if (!supported(p.decoder))
    throw UsageError(codec + ": decoder " + o.text("decoder") + " needs an instruction set this CPU lacks");
}
// The decoder loops of a bounded codec: `supported` says which this CPU runs, `best` which auto picks.
DecoderChoice decoder_choice(const std::string& codec, bool (*supported)(DecodePath), DecodePath (*best)());
std::size_t decode_working_bytes(std::span<const std::byte> bytes, const std::string& file);

// Single poses: the open checks the stream as decode does; each sample then decodes the whole segment
// that holds t (nd frames: rANS decodes in order from the segment start, and its end check needs it all).
class SegmentSampler final : public PoseSampler {
 public:
  SegmentSampler(std::span<const std::byte> bytes, const std::string& file, DecodePath path = DecodePath::automatic);
  ~SegmentSampler() override;
  Eigen::Index frames() const override;
  Eigen::Index dofs() const override;
  void sample(Eigen::Index t, std::span<float> pose) override;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

inline constexpr std::uint32_t kMagic = 0x31415242u;  // "BRA1"

}  // namespace bap::bounded
