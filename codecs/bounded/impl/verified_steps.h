#pragma once
// The guarantee both bounded codecs share (bounded-rans, bounded-pack):
// lever-arm steps, scaled until the measured FK error of the exact
// reconstruction meets the bound, and the input checks.
#include <cstdint>
#include <string>

#include "codecs/bounded/impl/allocation.h"
#include "codecs/motion/motion.h"

namespace bap::bounded::impl {

struct ScaleReport {
  double bound_scale = 0; // global step scale the analytic bound allows
  double final_scale = 0; // the scale written (≥ bound_scale when verified)
  double bound_cm = 0;    // analytic bound at final_scale (≥ measured)
  double measured_max_cm =
      0; // measured max joint error of the reconstruction (codec FK)
  int search_steps = 0; // FK evaluations
};

struct VerifiedSteps {
  Steps steps;
  MotionMatrix
      recon; // X on the steps' grid, as the decoder computes it (value_of)
  double max_units = 0;
};

// Throws UsageError/InputError (prefixed by `codec`) for a motion the
// containers cannot hold: column/skeleton mismatch, empty, above the limits, or
// a non-finite value.
void check_motion(const Motion &m, const std::string &codec,
                  std::uint64_t max_frames, std::uint64_t max_dofs,
                  std::uint64_t max_values);
// Throws UsageError unless 0.0001 ≤ max_error_cm ≤ 1000.
void check_max_error(double max_error_cm, const std::string &codec);

// The allocation, scaled until the measured max joint error just meets
// max_error_cm (verify), or at the analytic bound's scale (no verify). Every
// |k| stays below max_abs_k. With f32_product the steps are rounded to float
// first (steps.step holds those), and the reconstruction multiplies in float.
VerifiedSteps verified_steps(const Motion &m, double max_error_cm, bool verify,
                             const std::string &codec, ScaleReport &report,
                             double max_abs_k = kDefaultMaxAbsK,
                             Arithmetic arithmetic = Arithmetic::f64_product);

} // namespace bap::bounded::impl
