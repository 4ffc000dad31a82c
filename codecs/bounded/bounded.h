#pragma once
// bounded-rans: a motion codec with a guaranteed maximum joint error (cm) and a table-walk decoder.
// Per-dof quantiser steps from the skeleton's lever arms, scaled until the measured FK error of the
// exact reconstruction meets the bound; per-column order-1/order-2 prediction; 16-way interleaved
// static rANS with parametric per-column models per segment. Container: codecs/bounded/FORMAT.md.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "codecs/codec.h"
#include "codecs/motion/motion.h"

namespace bap::bounded {

enum class Predictor : std::uint8_t { automatic = 0, order1 = 1, order2 = 2 };
// The symbol decoder's instruction set; every path gives the same bits (automatic: the best this CPU has).
enum class DecodePath : std::uint8_t { automatic, scalar, avx2, avx512 };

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
StreamInfo probe(std::span<const std::byte> bytes, const std::string& file);
// UsageError when `path` names an instruction set this CPU lacks.
void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file,
            DecodePath path = DecodePath::automatic);
// Same output, the portable scalar loop (the reference the fast paths are tested against).
void decode_scalar(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file);
DecodePath best_decode_path();
const char* decode_path_name(DecodePath p);  // "auto", "scalar", "avx2", "avx512"
bool decode_path_supported(DecodePath p);
std::size_t decode_working_bytes(std::span<const std::byte> bytes, const std::string& file);

inline constexpr std::uint32_t kMagic = 0x31415242u;  // "BRA1"

}  // namespace bap::bounded
