#pragma once
// Forward kinematics for the QCP search: the same ASF convention as bap::ForwardKinematics
// (R = R_parent·C·M·C⁻¹, p = p_parent + R·offset), rearranged as Q = R·C so each bone costs one
// 3×3 product plus one column rotation per dof, and with the original motion's sines, cosines
// and poses cached: columns [0, FDF) are exact, so bones made only of them (and of exact
// ancestors) are copied from the original instead of recomputed.
#include <cstdint>
#include <vector>

#include "codecs/bapindex/impl/block_fk.h"
#include "codecs/motion/kinematics.h"

namespace bap::bapindex::impl {

class CachedFk {
 public:
  // `column_order` (stream column j = motion column order[j], FdfOrder::level): the first FDF
  // stream columns are the exact ones; default: the first FDF motion columns.
  CachedFk(const Skeleton& s, const MotionMatrix& original, const std::vector<std::uint16_t>* column_order = nullptr);
  static bool supports(const Skeleton& s) { return s.convention == Skeleton::Convention::asf; }

  const JointPositions& original() const { return pos_; }
  int joints() const { return static_cast<int>(bones_.size()); }

  // Joint positions of xhat (n × m, row-major, motion column order) whose first fdf stream columns
  // equal the original's.
  // `scratch` is per thread; out must be n × 3J.
  // `sc_hat` (n × m × 2, optional): sin, cos of xhat's angles in radians for columns ≥ fdf, when the
  // caller has them (the search tracks them by angle addition); otherwise they are computed.
  void positions(const float* xhat, std::size_t fdf, JointPositions& out, std::vector<double>& scratch,
                 const double* sc_hat = nullptr) const;
  // sin, cos of the original's angles (n × m × 2).
  const double* original_sincos() const { return sc_.data(); }
  // Σ ‖p − p̂‖ over frames and joints and the largest term (eq. 8), by the block kernel: xhat in
  // stream column order (n × m, row-major), its first fdf stream columns the original's.
  FkError error(const float* xhat_stream, std::size_t fdf, DecoderPath path, FkScratch& scratch) const {
    return block_fk_error(model_, xhat_stream, fdf, path, scratch);
  }
  const FkModel& block_model() const { return model_; }
  // Joints whose position is exactly the original's for this FDF (they contribute 0 to DEF).
  bool joint_exact(int j, std::size_t fdf) const { return bones_[static_cast<std::size_t>(j)].needs_cols <= fdf; }

 private:
  struct BoneInfo {
    int parent = -1;
    int first_col = 0;
    int rotations = 0;                 // rotation dofs, from the last to the first
    int rot_axis[3] = {0, 0, 0}, rot_col[3] = {0, 0, 0};
    int translations = 0;
    int tr_axis[3] = {0, 0, 0}, tr_col[3] = {0, 0, 0};
    double D[9];   // C⁻¹_parent · C (root: C)
    bool identity = false;  // D = I exactly
    double o[3];   // C⁻¹ · length · direction
    std::size_t needs_cols = 0;  // 1 + the last stream column of the bone and its ancestors
  };
  void build_block_model();
  void pose(const float* row, const double* sc_row, const double* sc_hat_row, std::size_t fdf, std::size_t frame,
            double* Q, double* p) const;

  std::size_t n_ = 0, m_ = 0;
  Eigen::Vector3d root_position_;
  std::vector<BoneInfo> bones_;
  std::vector<int> order_;     // parents first
  std::vector<std::size_t> rank_;  // motion column → stream position
  std::vector<double> sc_;     // n × m × 2: sin, cos of the original angles
  std::vector<double> Q_;      // n × J × 9: the original's Q = R·C
  JointPositions pos_;         // the original's positions
  FkModel model_;              // the same, in blocks of frames for block_fk_error
};

}  // namespace bap::bapindex::impl
