#pragma once
// Frame-rate reduction and trimming.
#include <string>

#include "codecs/motion/motion.h"

namespace bap {

// Keeps frames at times k/target (nearest earlier source frame); target must be ≤ fps. Throws UsageError.
Motion resample(const Motion& m, double target_fps);
// Keeps rows [a, b) (0-based, b exclusive); throws UsageError when out of range.
Motion trim(const Motion& m, Eigen::Index a, Eigen::Index b);
// Parses "A:B" (1-based frame numbers, inclusive; either side may be empty) against n frames.
std::pair<Eigen::Index, Eigen::Index> parse_frame_range(const std::string& spec, Eigen::Index n);

}  // namespace bap
