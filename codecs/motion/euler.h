#pragma once
// Euler continuity: a rotation has many Euler triples (each angle ± 360°, and for three distinct axes
// (a, b, c) ≡ (a + 180°, 180° − b, c + 180°) in the dof order). Motion capture files switch between
// them (wrist and thumb angles jump by ~180° between frames); picking, per frame, the triple closest
// to the previous frame's keeps every pose (FK) and makes the frame differences small.
#include "codecs/motion/motion.h"

namespace bap {

// Rewrites the rotation columns of X (n × m, row-major, Motion column order) in place: frame 0 stays,
// each later frame takes, per bone, the equivalent triple nearest (least squares, degrees) to the
// previous frame's. Bones with three rotational dofs about distinct axes get both identities;
// others only ± 360° per angle.
void make_euler_continuous(const std::vector<Column>& columns, double* X, Eigen::Index n, Eigen::Index m);
Motion euler_continuous(const Motion& m);  // the same on a copy (floats: values stay within float precision)

}  // namespace bap
