// Units, closed-loop prediction and quantization (the pipeline before the entropy coder).
#include <fmt/format.h>

#include <cmath>

#include "base/error.h"
#include "codecs/mpeg4/impl/units.h"
#include "codecs/mpeg4/mpeg4.h"

namespace bap::mpeg4 {

std::vector<int> column_steps(const Params& p, std::size_t columns) {
  if (p.iframe_interval < 0) throw UsageError(fmt::format("mpeg4: I-frame interval {} must be ≥ 0", p.iframe_interval));
  if (!std::isfinite(p.translation_unit) || p.translation_unit <= 0 || p.translation_unit > 1)
    throw UsageError(fmt::format("mpeg4: translation unit {} must be in (0, 1]", p.translation_unit));
  if (p.bqp == 0) {
    if (p.step < 1 || p.step > kMaxStep) throw UsageError(fmt::format("mpeg4: step {} must be in 1..{}", p.step, kMaxStep));
    if (!p.scale_index.empty()) throw UsageError("mpeg4: a bap_pred_scale index needs a BQP (bqp=B:I)");
    return std::vector<int>(columns, p.step);
  }
  if (p.bqp < 1 || p.bqp > 31) throw UsageError(fmt::format("mpeg4: BQP {} must be in 1..31", p.bqp));
  if (p.scale_index.size() > 1 && p.scale_index.size() != columns)
    throw UsageError(fmt::format("mpeg4: {} bap_pred_scale indices for {} columns (give 1 or {})", p.scale_index.size(),
                                 columns, columns));
  std::vector<int> steps(columns);
  for (std::size_t c = 0; c < columns; ++c) {
    const int index = p.scale_index.empty() ? 1 : p.scale_index.size() == 1 ? p.scale_index[0] : p.scale_index[c];
    if (index < 1 || index > 31)
      throw UsageError(fmt::format("mpeg4: bap_pred_scale index {} must be in 1..31 (0 would give step 0)", index));
    steps[c] = p.bqp * kBapPredScale[static_cast<std::size_t>(index)];
  }
  return steps;
}

Quantized quantize(const Motion& m, const Params& p) {
  const Eigen::Index n = m.frames(), cols = m.dofs();
  if (static_cast<std::size_t>(cols) != m.columns.size())
    throw UsageError(fmt::format("mpeg4: motion {} has {} columns described but {} in X", m.source, m.columns.size(), cols));
  if (n == 0 || cols == 0) throw InputError::whole_file(m.source, "motion is empty: nothing to encode");
  Quantized q;
  q.frames = n;
  q.dofs = cols;
  q.steps = column_steps(p, static_cast<std::size_t>(cols));
  q.iframe_interval = p.iframe_interval;
  q.segments = p.iframe_interval == 0 ? 1 : static_cast<std::size_t>((n + p.iframe_interval - 1) / p.iframe_interval);
  q.rotation.resize(static_cast<std::size_t>(cols));
  std::vector<double> factor(static_cast<std::size_t>(cols));
  for (Eigen::Index c = 0; c < cols; ++c) {
    const auto cu = static_cast<std::size_t>(c);
    q.rotation[cu] = is_rotation(m.columns[cu].dof) ? 1 : 0;
    factor[cu] = impl::to_unit_factor(q.rotation[cu], kAngleUnitRad, p.translation_unit);
  }
  const std::size_t values = static_cast<std::size_t>(n * cols);
  q.units.resize(values);
  q.residual.assign(values, 0);
  q.recon.resize(values);
  for (Eigen::Index t = 0; t < n; ++t) {
    for (Eigen::Index c = 0; c < cols; ++c) {
      const auto cu = static_cast<std::size_t>(c);
      const std::size_t i = static_cast<std::size_t>(t * cols + c);
      const double x = m.X(t, c);
      const double scaled = x * factor[cu];
      if (!std::isfinite(scaled) || std::abs(scaled) >= static_cast<double>(impl::kMaxAbsUnits))
        throw InputError::whole_file(
            m.source, fmt::format("frame {} column {} ({}): value {} is {} for the BAP units", t + m.first_frame, c,
                                  m.columns[cu].name, x, std::isfinite(x) ? "too large" : "not a finite number"));
      const auto u = static_cast<std::int32_t>(std::llround(scaled));
      q.units[i] = u;
      if (q.is_iframe(t)) {
        q.recon[i] = u;  // the I-frame is the initial pose, as the paper sends it
      } else {
        // Closed loop: predict from the reconstructed previous frame so quantization error does not pile up.
        const std::int64_t prev = q.recon[i - static_cast<std::size_t>(cols)];
        const std::int64_t level = impl::quantize(std::int64_t{u} - prev, q.steps[cu]);
        q.residual[i] = static_cast<std::int32_t>(level);
        q.recon[i] = static_cast<std::int32_t>(prev + level * q.steps[cu]);
      }
    }
  }
  return q;
}

MotionMatrix closed_loop_reference(const Motion& m, const Params& p) {
  const Quantized q = quantize(m, p);
  MotionMatrix X(q.frames, q.dofs);
  for (Eigen::Index c = 0; c < q.dofs; ++c) {
    const double f = impl::from_unit_factor(q.rotation[static_cast<std::size_t>(c)], kAngleUnitRad, p.translation_unit);
    for (Eigen::Index t = 0; t < q.frames; ++t)
      X(t, c) = impl::from_units(q.recon[static_cast<std::size_t>(t * q.dofs + c)], f);
  }
  return X;
}

}  // namespace bap::mpeg4
