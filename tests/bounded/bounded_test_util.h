#pragma once
// Shared helpers for the bounded-rans tests, and a forward kinematics of their own (not the codec's).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "codecs/bounded/bounded.h"
#include "base/checksum.h"
#include "base/error.h"
#include "codecs/motion/kinematics.h"
#include "codecs/motion/io.h"
#include "test_data.h"

namespace bap::test {

inline const Motion& bounded_clip(const std::string& name) {
  static std::map<std::string, Motion> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, read_motion(data_file(name + ".amc"))).first;
  return it->second;
}

inline MotionMatrix bounded_decode(const std::vector<std::byte>& bytes, const std::string& file = "test.bra") {
  const StreamInfo info = bounded::stream_info(bytes, file);
  MotionMatrix X(info.frames, info.dofs);
  bounded::decode(bytes, X, file);
  return X;
}

inline bool same_bits(const MotionMatrix& a, const MotionMatrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * static_cast<std::size_t>(a.size())) == 0;
}

inline void reseal_bra(std::vector<std::byte>& bytes) {
  const std::uint32_t sum = checksum32(std::span(bytes).first(bytes.size() - 4));
  std::memcpy(bytes.data() + bytes.size() - 4, &sum, 4);
}

// An independent FK: plain 3×3 arrays, the ASF rule R = R_parent·C·M·C⁻¹ and p = p_parent + R·(l·d),
// the BVH rule p = p_parent + R_parent·offset, R = R_parent·M. Joint 0 is the root position.
struct Mat3 {
  double a[3][3];
  static Mat3 identity() { return {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}; }
  Mat3 operator*(const Mat3& o) const {
    Mat3 r{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        r.a[i][j] = a[i][0] * o.a[0][j] + a[i][1] * o.a[1][j] + a[i][2] * o.a[2][j];
    return r;
  }
  Mat3 transposed() const {
    Mat3 r{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.a[i][j] = a[j][i];
    return r;
  }
  void apply(const double v[3], double out[3]) const {
    for (int i = 0; i < 3; ++i) out[i] = a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2];
  }
};

inline Mat3 rot(int axis, double deg) {
  const double r = deg * M_PI / 180, c = std::cos(r), s = std::sin(r);
  Mat3 m = Mat3::identity();
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  m.a[i][i] = c;
  m.a[i][j] = -s;
  m.a[j][i] = s;
  m.a[j][j] = c;
  return m;
}

// Every joint of every frame: n rows of 3J doubles.
inline std::vector<std::vector<double>> test_fk(const Skeleton& s, const MotionMatrix& X) {
  const std::size_t nb = s.bones.size();
  const bool asf = s.convention == Skeleton::Convention::asf;
  std::vector<int> first(nb);
  for (std::size_t b = 0, c = 0; b < nb; ++b) {
    first[b] = static_cast<int>(c);
    c += s.bones[b].dofs.size();
  }
  std::vector<Mat3> C(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    Mat3 m = Mat3::identity();
    if (asf)
      for (char ch : s.bones[b].axis_order) {
        const int ax = (ch == 'X' || ch == 'x') ? 0 : (ch == 'Y' || ch == 'y') ? 1 : 2;
        m = rot(ax, s.bones[b].axis_deg[ax]) * m;
      }
    C[b] = m;
  }
  // Parents before children: repeat until every bone is placed (the file order need not be).
  std::vector<std::vector<double>> out(static_cast<std::size_t>(X.rows()), std::vector<double>(3 * nb));
  std::vector<Mat3> R(nb);
  for (Eigen::Index t = 0; t < X.rows(); ++t) {
    std::vector<bool> done(nb, false);
    std::size_t placed = 0;
    while (placed < nb) {
      for (std::size_t b = 0; b < nb; ++b) {
        const Bone& bone = s.bones[b];
        if (done[b] || (bone.parent >= 0 && !done[static_cast<std::size_t>(bone.parent)])) continue;
        Mat3 M = Mat3::identity();
        double tr[3] = {0, 0, 0};
        for (std::size_t k = 0; k < bone.dofs.size(); ++k) {
          const double v = X(t, first[b] + static_cast<int>(k));
          const int ax = static_cast<int>(bone.dofs[k]) % 3;
          if (bone.dofs[k] >= DofKind::rx)
            M = asf ? rot(ax, v) * M : M * rot(ax, v);
          else
            tr[ax] = v;
        }
        double* p = out[static_cast<std::size_t>(t)].data() + 3 * b;
        const double off[3] = {bone.length * bone.direction.x(), bone.length * bone.direction.y(),
                               bone.length * bone.direction.z()};
        if (bone.parent < 0) {
          R[b] = asf ? C[b] * M * C[b].transposed() : M;
          for (int i = 0; i < 3; ++i) p[i] = tr[i] + (asf ? s.root_position[i] : off[i]);
        } else {
          const auto pb = static_cast<std::size_t>(bone.parent);
          const double* pp = out[static_cast<std::size_t>(t)].data() + 3 * pb;
          double d[3];
          if (asf) {
            R[b] = R[pb] * C[b] * M * C[b].transposed();
            R[b].apply(off, d);
          } else {
            R[pb].apply(off, d);
            R[b] = R[pb] * M;
          }
          for (int i = 0; i < 3; ++i) p[i] = pp[i] + d[i];
        }
        done[b] = true;
        ++placed;
      }
    }
  }
  return out;
}

// Largest joint distance between two motions of one skeleton, in cm.
inline double test_max_error_cm(const Skeleton& s, const MotionMatrix& a, const MotionMatrix& b) {
  const auto pa = test_fk(s, a), pb = test_fk(s, b);
  double worst = 0;
  for (std::size_t t = 0; t < pa.size(); ++t)
    for (std::size_t j = 0; j + 2 < pa[t].size(); j += 3) {
      const double dx = pa[t][j] - pb[t][j], dy = pa[t][j + 1] - pb[t][j + 1], dz = pa[t][j + 2] - pb[t][j + 2];
      worst = std::max(worst, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  return worst * s.metres_per_unit * 100;
}

// CMU trials the other tests never read: /work/shared/data/cmu (or ../shared beside the checkout).
inline std::filesystem::path unseen_cmu_dir() {
  for (const auto& p : {source_dir().parent_path() / "shared" / "data" / "cmu",
                        source_dir().parent_path().parent_path() / "shared" / "data" / "cmu",
                        std::filesystem::path("/work/shared/data/cmu")})
    if (std::filesystem::is_directory(p)) return p;
  return {};
}

}  // namespace bap::test
