#include "codecs/motion/resample.h"

#include <fmt/format.h>

#include <cmath>

#include "base/error.h"
#include "codecs/motion/impl/text.h"

namespace bap {

Motion resample(const Motion& m, double target) {
  if (!(target > 0) || !std::isfinite(target)) throw UsageError(fmt::format("--fps must be positive, not {}", target));
  if (target > m.fps + 1e-9)
    throw UsageError(fmt::format("--fps {} is above the clip's {} fps; only dropping frames is supported", target, m.fps));
  Motion out;
  out.skeleton = m.skeleton;
  out.columns = m.columns;
  out.source = m.source;
  out.first_frame = m.first_frame;
  out.fps = target;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index k = 0;; ++k) {
    // the source frame at or just before time k / target
    const auto i = static_cast<Eigen::Index>(std::floor(static_cast<double>(k) * m.fps / target + 1e-9));
    if (i >= m.X.rows()) break;
    keep.push_back(i);
  }
  out.X.resize(static_cast<Eigen::Index>(keep.size()), m.X.cols());
  for (std::size_t r = 0; r < keep.size(); ++r) out.X.row(static_cast<Eigen::Index>(r)) = m.X.row(keep[r]);
  return out;
}

Motion trim(const Motion& m, Eigen::Index a, Eigen::Index b) {
  if (a < 0 || b > m.X.rows() || a >= b)
    throw UsageError(fmt::format("frame range [{}, {}) is empty or outside the clip's {} frames", a + 1, b, m.X.rows()));
  Motion out = m;
  out.X = m.X.middleRows(a, b - a);
  out.first_frame = m.first_frame + static_cast<int>(a);
  return out;
}

std::pair<Eigen::Index, Eigen::Index> parse_frame_range(const std::string& spec, Eigen::Index n) {
  auto colon = spec.find(':');
  if (colon == std::string::npos) throw UsageError("--frames must be A:B (1-based, inclusive), not '" + spec + "'");
  auto side = [&](std::string_view s, Eigen::Index dflt) -> Eigen::Index {
    if (s.empty()) return dflt;
    long long v;
    if (!impl::parse_int(s, v) || v < 1) throw UsageError("--frames: '" + std::string(s) + "' is not a frame number ≥ 1");
    return static_cast<Eigen::Index>(v);
  };
  const Eigen::Index a = side(std::string_view(spec).substr(0, colon), 1);
  const Eigen::Index b = side(std::string_view(spec).substr(colon + 1), n);
  if (a > b || b > n) throw UsageError(fmt::format("--frames {}: the clip has frames 1..{}", spec, n));
  return {a - 1, b};
}

}  // namespace bap
