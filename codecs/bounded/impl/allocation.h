#pragma once
// Per-dof quantiser steps from the skeleton's lever arms, and the verified global scale.
#include <cstdint>
#include <vector>

#include "codecs/bounded/impl/steps.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/motion.h"

namespace bap::bounded::impl {

// The allocation's shape: step_c = g · shape_c. A rotation error δ (rad) at a dof moves every
// point below its joint by ≤ δ·r; shape_c = 1 / (r_c · π/180 / 2) gives each dof of a chain an
// equal share of the bound (the Lagrangian optimum of Σ log step under one chain's linear bound).
struct Allocation {
  std::vector<double> shape;    // per column, ASF units (degrees or length units) per unit of g
  std::vector<double> lever;    // per column: r in length units (translations: 1)
  std::vector<std::vector<int>> chain_columns;  // per joint: the columns whose error reaches it
  std::vector<std::uint8_t> rotation;           // per column
};

Allocation lever_arm_allocation(const Motion& m, const JointPositions& original);

// The analytic bound (length units) of the worst joint for these steps.
double bound_of(const Allocation& a, const std::vector<double>& steps);

// Steps as stored (base and codes) for a global scale g; each at least max|x| / max_abs_k, so
// every k and every residual fits an int32.
inline constexpr double kDefaultMaxAbsK = double(1 << 28);
struct Steps {
  float base = 0;
  std::vector<std::uint8_t> code;
  std::vector<double> step;  // step_of(base, code), what the coder uses
};
Steps steps_for(const Allocation& a, double g, const MotionMatrix& X, double max_abs_k = kDefaultMaxAbsK);

// X on the grid of the steps, in the decoder's arithmetic. k (row-major n × m) when asked for.
void quantize(const MotionMatrix& X, const std::vector<double>& step, MotionMatrix& recon,
              std::vector<std::int32_t>* k = nullptr, Arithmetic a = Arithmetic::f64_product);

}  // namespace bap::bounded::impl
