#pragma once
// ACL's error metric on our skeletons: virtual points at a shell distance from each bone's transform,
// along its local x and y axes, carried to object space by the raw and by the lossy pose; a sample's
// error is the larger of the two points' distances (acl::qvvf_transform_error_metric without scale,
// nfrechette/acl includes/acl/compression/transform_error_metrics.h; ACL's CMU figures use 3 cm).
#include <cstddef>

#include "codecs/motion/kinematics.h"

namespace bap {

struct VirtualPointError {
  double max_cm = 0, p99_cm = 0, mean_cm = 0;  // over every (frame, bone) sample
  std::size_t samples = 0;                     // frames × bones
  Eigen::Index max_frame = 0;
  int max_bone = 0;
};

// `raw` and `lossy`: n × m in Motion column order for fk's skeleton. Bones of every length count (a
// transform is there even where the bone has no length). p99: the nearest-rank percentile the joint
// distortion uses (metrics.cpp).
VirtualPointError virtual_point_error(const ForwardKinematics& fk, const MotionMatrix& raw, const MotionMatrix& lossy,
                                      double metres_per_unit, double shell_cm = 3.0);

}  // namespace bap
