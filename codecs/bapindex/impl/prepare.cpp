#include "codecs/bapindex/impl/prepare.h"

#include <fmt/format.h>

#include <cmath>

#include "base/error.h"

namespace bap::bapindex::impl {

Prepared prepare(const Motion& mo, const Params& p) {
  Prepared pr;
  pr.n = static_cast<std::size_t>(mo.frames());
  pr.m = static_cast<std::size_t>(mo.dofs());
  validate(p, pr.m);
  if (pr.n == 0) throw UsageError(fmt::format("{}: cannot encode an empty motion (0 frames)", mo.source));
  if (pr.n > kMaxFrames)
    throw UsageError(fmt::format("{}: {} frames exceed the format's limit of {}", mo.source, pr.n, kMaxFrames));
  if (mo.columns.size() != pr.m)
    throw UsageError(fmt::format("{}: motion has {} columns but {} column levels", mo.source, pr.m, mo.columns.size()));
  const std::size_t n = pr.n, m = pr.m;
  pr.level.resize(m);
  pr.weight.resize(m);
  for (std::size_t c = 0; c < m; ++c) {
    const int lv = mo.columns[c].level;
    if (lv < 1) throw UsageError(fmt::format("{}: column {} has level {} (levels start at 1)", mo.source, c, lv));
    pr.level[c] = lv;
    pr.weight[c] = std::pow(static_cast<double>(lv), -p.alpha);  // eq. 1
  }
  pr.xu.resize(n * m);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < m; ++c) {
      const float v = mo.X(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c));
      if (!std::isfinite(v))
        throw InputError::whole_file(mo.source, fmt::format("non-finite value {} at frame {}, column {}", v, i, c));
      pr.xu[i * m + c] = v;
    }
  if (p.unwrap) {
    // Rotation columns only: a jump beyond ±180° is taken the short way round (lossless modulo 360°).
    for (std::size_t c = static_cast<std::size_t>(p.fdf); c < m; ++c) {
      if (!is_rotation(mo.columns[c].dof)) continue;
      double turns = 0;
      for (std::size_t i = 1; i < n; ++i) {
        const double raw = double(mo.X(Eigen::Index(i), Eigen::Index(c))) - mo.X(Eigen::Index(i - 1), Eigen::Index(c));
        if (std::abs(raw) > 180.0) turns -= std::round(raw / 360.0);
        pr.xu[i * m + c] = double(mo.X(Eigen::Index(i), Eigen::Index(c))) + 360.0 * turns;
      }
    }
  }
  const std::size_t rows = n - 1;
  pr.d.resize(rows * m);
  pr.key.resize(rows * m);
  constexpr double kMaxKey = 9.0e15;  // below 2^53: llround stays exact
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t c = 0; c < m; ++c) {
      const double dv = pr.xu[(i + 1) * m + c] - pr.xu[i * m + c];
      const double scaled = dv * p.rqt;
      if (!(std::abs(scaled) < kMaxKey))
        throw UsageError(fmt::format("{}: rqt {} is too fine for the difference {} at frame {}, column {}", mo.source,
                                     p.rqt, dv, i + 1, c));
      pr.d[i * m + c] = dv;
      pr.key[i * m + c] = std::llround(scaled);
    }
  return pr;
}

}  // namespace bap::bapindex::impl
