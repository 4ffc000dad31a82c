#pragma once
// The paper's distortion DEF (eq. 7–8) and companions, on FK joint positions.
#include <span>
#include <vector>

#include "codecs/motion/kinematics.h"

namespace bap {

struct Distortion {
  double def = 0;         // eq. 8: Σ_joints Σ_frames ‖p − p̂‖ / n, length units
  double max_error = 0;   // largest single-joint distance, length units
  double p99_error = 0;   // 99th percentile of the per-joint, per-frame distances
  double rms_error = 0;   // RMS of the same distances
  Eigen::Index max_frame = 0;  // where max_error is (the first such): row, and joint (bone index)
  int max_joint = 0;
  double metres_per_unit = 0.0254 / 0.45;
  double def_cm() const { return def * metres_per_unit * 100; }
  double max_cm() const { return max_error * metres_per_unit * 100; }
  double p99_cm() const { return p99_error * metres_per_unit * 100; }
  double rms_cm() const { return rms_error * metres_per_unit * 100; }
};

// Both matrices n × 3J from ForwardKinematics; `joints` lists the joints counted (empty: all;
// distinct_joints() counts each point once).
Distortion distortion(const JointPositions& original, const JointPositions& reconstructed, double metres_per_unit,
                      std::span<const int> joints = {});
// DEF only (eq. 7–8), no percentile: the fast path the QCP search calls per grid point.
double def_only(const JointPositions& original, const JointPositions& reconstructed);

// Convenience: FK both motions then compare (same skeleton, same n×m), over distinct_joints().
Distortion distortion(const Motion& original, const MotionMatrix& reconstructed);

}  // namespace bap
