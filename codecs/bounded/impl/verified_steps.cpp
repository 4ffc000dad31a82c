#include "codecs/bounded/impl/verified_steps.h"

#include <fmt/format.h>

#include <cmath>

#include "codecs/bounded/impl/steps.h"
#include "base/error.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/metrics.h"

namespace bap::bounded::impl {

void check_motion(const Motion &m, const std::string &codec,
                  std::uint64_t max_frames, std::uint64_t max_dofs,
                  std::uint64_t max_values) {
  if (static_cast<std::size_t>(m.dofs()) != m.columns.size() ||
      static_cast<std::size_t>(m.dofs()) != m.skeleton.dof_count())
    throw UsageError(fmt::format(
        "{}: motion {} has {} columns, {} described, skeleton {} dofs", codec,
        m.source, m.dofs(), m.columns.size(), m.skeleton.dof_count()));
  if (m.frames() == 0 || m.dofs() == 0)
    throw InputError::whole_file(m.source,
                                 "motion is empty: nothing to encode");
  if (static_cast<std::uint64_t>(m.frames()) > max_frames ||
      static_cast<std::uint64_t>(m.dofs()) > max_dofs ||
      static_cast<std::uint64_t>(m.frames()) *
              static_cast<std::uint64_t>(m.dofs()) >
          max_values)
    throw UsageError(
        fmt::format("{}: {} frames × {} dofs is more than the container holds",
                    codec, m.frames(), m.dofs()));
  for (Eigen::Index t = 0; t < m.frames(); ++t)
    for (Eigen::Index c = 0; c < m.dofs(); ++c)
      if (!std::isfinite(m.X(t, c)))
        throw InputError::whole_file(
            m.source,
            fmt::format("frame {} column {}: value is not a finite number",
                        t + m.first_frame, c));
}

void check_max_error(double max_error_cm, const std::string &codec) {
  if (!std::isfinite(max_error_cm) || max_error_cm < 1e-4 ||
      max_error_cm > 1000)
    throw UsageError(fmt::format(
        "{}: max-error {} cm must be in [0.0001, 1000]", codec, max_error_cm));
}

VerifiedSteps verified_steps(const Motion &m, double max_error_cm, bool verify,
                             const std::string &codec, ScaleReport &rep,
                             double max_abs_k, Arithmetic arithmetic) {
  ForwardKinematics fk(m.skeleton);
  const JointPositions P = fk.positions(m.X);
  const Allocation a = lever_arm_allocation(m, P);
  const double mpu = m.skeleton.metres_per_unit;
  const double target = max_error_cm / 100 / mpu * (1 - 1e-9); // length units
  // g0: the analytic bound alone meets the target (steps_for only rounds steps
  // down).
  std::vector<double> unit(a.shape);
  const double g0 = target / bound_of(a, unit);
  rep.bound_scale = g0;
  JointPositions Q;
  auto evaluate = [&](double g) {
    VerifiedSteps s;
    s.steps = steps_for(a, g, m.X, max_abs_k);
    if (arithmetic == Arithmetic::f32_product)
      for (double &st : s.steps.step)
        st = static_cast<float>(st);
    quantize(m.X, s.steps.step, s.recon, nullptr, arithmetic);
    fk.positions(s.recon, Q);
    s.max_units = distortion(P, Q, mpu).max_error;
    ++rep.search_steps;
    return s;
  };
  VerifiedSteps best = evaluate(g0);
  double lo = g0;
  for (int i = 0; i < 40 && best.max_units > target; ++i)
    best = evaluate(lo /= 2); // float rounding only
  if (best.max_units > target)
    throw UsageError(fmt::format("{}: max-error {} cm cannot be met on {}",
                                 codec, max_error_cm, m.source));
  if (verify) {
    double hi = lo * 2;
    for (int i = 0; i < 12; ++i) {
      VerifiedSteps s = evaluate(hi);
      if (s.max_units > target)
        break;
      best = std::move(s);
      lo = hi;
      hi *= 2;
    }
    for (int i = 0; i < 10; ++i) {
      const double mid = std::sqrt(lo * hi);
      VerifiedSteps s = evaluate(mid);
      if (s.max_units <= target) {
        best = std::move(s);
        lo = mid;
      } else {
        hi = mid;
      }
    }
  }
  rep.final_scale = lo;
  rep.bound_cm = bound_of(a, best.steps.step) * mpu * 100;
  rep.measured_max_cm = best.max_units * mpu * 100;
  return best;
}

} // namespace bap::bounded::impl
