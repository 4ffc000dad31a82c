#include "codecs/motion/euler.h"

#include <array>
#include <cmath>
#include <map>

namespace bap {
namespace {

// v + 360k nearest to `target`.
double nearest_turn(double v, double target) { return v + 360.0 * std::round((target - v) / 360.0); }

}  // namespace

void make_euler_continuous(const std::vector<Column>& columns, double* X, Eigen::Index n, Eigen::Index m) {
  std::map<int, std::vector<Eigen::Index>> by_bone;  // rotation columns of each bone, in dof order
  for (Eigen::Index c = 0; c < m && c < static_cast<Eigen::Index>(columns.size()); ++c)
    if (is_rotation(columns[static_cast<std::size_t>(c)].dof)) by_bone[columns[static_cast<std::size_t>(c)].bone].push_back(c);
  for (const auto& [bone, cols] : by_bone) {
    const bool triple = cols.size() == 3 && dof_axis(columns[static_cast<std::size_t>(cols[0])].dof) !=
                                                dof_axis(columns[static_cast<std::size_t>(cols[1])].dof) &&
                        dof_axis(columns[static_cast<std::size_t>(cols[1])].dof) !=
                            dof_axis(columns[static_cast<std::size_t>(cols[2])].dof) &&
                        dof_axis(columns[static_cast<std::size_t>(cols[0])].dof) !=
                            dof_axis(columns[static_cast<std::size_t>(cols[2])].dof);
    for (Eigen::Index i = 1; i < n; ++i) {
      const double* prev = X + (i - 1) * m;
      double* row = X + i * m;
      if (!triple) {
        for (Eigen::Index c : cols) row[c] = nearest_turn(row[c], prev[c]);
        continue;
      }
      const double a = row[cols[0]], b = row[cols[1]], c = row[cols[2]];
      const std::array<std::array<double, 3>, 2> cand = {{{a, b, c}, {a + 180.0, 180.0 - b, c + 180.0}}};
      double best = INFINITY;
      std::array<double, 3> pick{};
      for (const auto& t : cand) {
        std::array<double, 3> u;
        double dist = 0;
        for (int k = 0; k < 3; ++k) {
          u[static_cast<std::size_t>(k)] = nearest_turn(t[static_cast<std::size_t>(k)], prev[cols[static_cast<std::size_t>(k)]]);
          const double d = u[static_cast<std::size_t>(k)] - prev[cols[static_cast<std::size_t>(k)]];
          dist += d * d;
        }
        if (dist < best) {
          best = dist;
          pick = u;
        }
      }
      for (int k = 0; k < 3; ++k) row[cols[static_cast<std::size_t>(k)]] = pick[static_cast<std::size_t>(k)];
    }
  }
}

Motion euler_continuous(const Motion& m) {
  Motion out = m;
  const Eigen::Index n = m.frames(), w = m.dofs();
  std::vector<double> x(static_cast<std::size_t>(n * w));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index c = 0; c < w; ++c) x[static_cast<std::size_t>(i * w + c)] = m.X(i, c);
  make_euler_continuous(m.columns, x.data(), n, w);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index c = 0; c < w; ++c) out.X(i, c) = static_cast<float>(x[static_cast<std::size_t>(i * w + c)]);
  return out;
}

}  // namespace bap
