#include "codecs/bapindex/impl/cached_fk.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "base/error.h"

namespace bap::bapindex::impl {

namespace {

constexpr double kDeg = M_PI / 180.0;

void store(const Eigen::Matrix3d& a, double* out) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = a(r, c);
}

// A = A · R_axis(θ), A row-major 3×3: only two columns change.
template <int I, int J>
inline void rotate_pair(double* A, double s, double c) {
  for (int r = 0; r < 3; ++r) {
    const double ai = A[3 * r + I], aj = A[3 * r + J];
    A[3 * r + I] = c * ai + s * aj;
    A[3 * r + J] = -s * ai + c * aj;
  }
}
inline void rotate_columns(double* A, int axis, double s, double c) {
  switch (axis) {
    case 0: rotate_pair<1, 2>(A, s, c); break;  // R_x
    case 1: rotate_pair<2, 0>(A, s, c); break;  // R_y
    default: rotate_pair<0, 1>(A, s, c); break; // R_z
  }
}

inline void mul33(const double* a, const double* b, double* out) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = a[3 * r] * b[c] + a[3 * r + 1] * b[3 + c] + a[3 * r + 2] * b[6 + c];
}

}  // namespace

CachedFk::CachedFk(const Skeleton& s, const MotionMatrix& X, const std::vector<std::uint16_t>* column_order) {
  if (!supports(s)) throw UsageError("CachedFk: only the ASF convention is supported");
  n_ = static_cast<std::size_t>(X.rows());
  m_ = static_cast<std::size_t>(X.cols());
  if (m_ != s.dof_count()) throw UsageError("CachedFk: motion and skeleton differ in dof count");
  root_position_ = s.root_position;
  rank_.resize(m_);
  for (std::size_t c = 0; c < m_; ++c) rank_[c] = c;
  if (column_order) {
    if (column_order->size() != m_) throw UsageError("CachedFk: column order and motion differ in dof count");
    for (std::size_t j = 0; j < m_; ++j) rank_[(*column_order)[j]] = j;
  }
  const std::size_t J = s.bones.size();
  bones_.resize(J);
  std::vector<Eigen::Matrix3d> C(J);
  int col = 0;
  for (std::size_t b = 0; b < J; ++b) {
    const Bone& bone = s.bones[b];
    C[b] = euler_to_matrix(bone.axis_deg, bone.axis_order);
    bones_[b].parent = bone.parent;
    bones_[b].first_col = col;
    if (bone.dofs.size() > 6) throw UsageError("CachedFk: a bone has more than 6 dofs");
    // M = R_last ··· R_first (the first dof is applied first): right-multiply from the last.
    for (std::size_t k = bone.dofs.size(); k-- > 0;) {
      const DofKind d = bone.dofs[k];
      BoneInfo& bi = bones_[b];
      if (is_rotation(d)) {
        if (bi.rotations == 3) throw UsageError("CachedFk: a bone has more than 3 rotations");
        bi.rot_axis[bi.rotations] = dof_axis(d);
        bi.rot_col[bi.rotations++] = col + static_cast<int>(k);
      } else {
        if (bi.translations == 3) throw UsageError("CachedFk: a bone has more than 3 translations");
        bi.tr_axis[bi.translations] = dof_axis(d);
        bi.tr_col[bi.translations++] = col + static_cast<int>(k);
      }
    }
    col += static_cast<int>(bone.dofs.size());
  }
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    order_.push_back(b);
    const auto& ch = s.bones[static_cast<std::size_t>(b)].children;
    for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
  }
  if (order_.size() != J) throw UsageError("CachedFk: skeleton hierarchy does not reach every bone");
  for (int b : order_) {
    BoneInfo& bi = bones_[static_cast<std::size_t>(b)];
    const Bone& bone = s.bones[static_cast<std::size_t>(b)];
    const Eigen::Matrix3d Cinv = C[static_cast<std::size_t>(b)].transpose();
    // A bone whose axis is its parent's (most ASF spine, shin and forearm bones) has D = I: kept
    // exact, not as C⁻¹·C's rounding, so the block FK can skip the product.
    const Eigen::Matrix3d& Cb = C[static_cast<std::size_t>(b)];
    const Eigen::Matrix3d D = bi.parent < 0 ? Cb : Eigen::Matrix3d(C[static_cast<std::size_t>(bi.parent)].transpose() * Cb);
    bi.identity = bi.parent < 0 ? Cb == Eigen::Matrix3d::Identity() : Cb == C[static_cast<std::size_t>(bi.parent)];
    store(bi.identity ? Eigen::Matrix3d::Identity() : D, bi.D);
    const Eigen::Vector3d o = Cinv * (bone.length * bone.direction);
    bi.o[0] = o.x(), bi.o[1] = o.y(), bi.o[2] = o.z();
    bi.needs_cols = 0;  // 1 + the highest stream position among the bone's columns
    for (std::size_t k = 0; k < bone.dofs.size(); ++k)
      bi.needs_cols = std::max(bi.needs_cols, rank_[static_cast<std::size_t>(bi.first_col) + k] + 1);
    if (bi.parent >= 0) bi.needs_cols = std::max(bi.needs_cols, bones_[static_cast<std::size_t>(bi.parent)].needs_cols);
  }
  sc_.resize(n_ * m_ * 2);
  for (std::size_t i = 0; i < n_ * m_; ++i) {
    const double a = static_cast<double>(X.data()[i]) * kDeg;
    sc_[2 * i] = std::sin(a);
    sc_[2 * i + 1] = std::cos(a);
  }
  Q_.resize(n_ * J * 9);
  pos_.resize(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(3 * J));
  for (std::size_t i = 0; i < n_; ++i)
    pose(X.data() + i * m_, sc_.data() + i * m_ * 2, nullptr, 0, i, Q_.data() + i * J * 9,
         pos_.row(static_cast<Eigen::Index>(i)).data());
  build_block_model();
}

void CachedFk::build_block_model() {
  const std::size_t J = bones_.size(), L = kFkLanes;
  FkModel& M = model_;
  M.n = n_;
  M.m = m_;
  M.blocks = (n_ + L - 1) / L;
  for (int r = 0; r < 3; ++r) M.root_position[r] = root_position_[r];
  std::vector<int> index_of(J);  // bone → its place in order_
  for (std::size_t k = 0; k < J; ++k) index_of[static_cast<std::size_t>(order_[k])] = static_cast<int>(k);
  M.bones.resize(J);
  for (std::size_t k = 0; k < J; ++k) {
    const BoneInfo& bi = bones_[static_cast<std::size_t>(order_[k])];
    FkBone& fb = M.bones[k];
    fb.parent = bi.parent < 0 ? -1 : index_of[static_cast<std::size_t>(bi.parent)];
    fb.rotations = bi.rotations;
    for (int q = 0; q < bi.rotations; ++q) {
      fb.rot_axis[q] = bi.rot_axis[q];
      fb.rot_col[q] = static_cast<std::uint32_t>(bi.rot_col[q]);
      fb.rot_stream[q] = static_cast<std::uint32_t>(rank_[static_cast<std::size_t>(bi.rot_col[q])]);
    }
    fb.translations = bi.translations;
    for (int q = 0; q < bi.translations; ++q) {
      fb.tr_axis[q] = bi.tr_axis[q];
      fb.tr_stream[q] = static_cast<std::uint32_t>(rank_[static_cast<std::size_t>(bi.tr_col[q])]);
    }
    std::memcpy(fb.D, bi.D, sizeof fb.D);
    fb.identity = bi.identity;
    std::memcpy(fb.o, bi.o, sizeof fb.o);
    fb.needs_cols = bi.needs_cols;
    if (fb.parent >= 0) M.bones[static_cast<std::size_t>(fb.parent)].has_children = true;
  }
  M.original.resize(M.blocks * J * 12 * L);
  M.original_sc.resize(M.blocks * m_ * 2 * L);
  for (std::size_t blk = 0; blk < M.blocks; ++blk)
    for (std::size_t l = 0; l < L; ++l) {
      const std::size_t i = std::min(blk * L + l, n_ - 1);
      for (std::size_t k = 0; k < J; ++k) {
        const std::size_t b = static_cast<std::size_t>(order_[k]);
        double* out = M.original.data() + (blk * J + k) * 12 * L + l;
        for (std::size_t q = 0; q < 9; ++q) out[q * L] = Q_[(i * J + b) * 9 + q];
        for (std::size_t r = 0; r < 3; ++r)
          out[(9 + r) * L] = pos_(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(3 * b + r));
      }
      for (std::size_t c = 0; c < m_; ++c) {
        double* out = M.original_sc.data() + (blk * m_ + c) * 2 * L + l;
        out[0] = sc_[(i * m_ + c) * 2];
        out[L] = sc_[(i * m_ + c) * 2 + 1];
      }
    }
}

void CachedFk::pose(const float* row, const double* sc_row, const double* sc_hat_row, std::size_t fdf,
                    std::size_t frame, double* Q, double* p) const {
  const std::size_t J = bones_.size();
  const bool cached = Q != Q_.data() + frame * J * 9;  // false while the cache itself is being built
  const double* Qo = Q_.data() + frame * J * 9;
  const double* po = pos_.row(static_cast<Eigen::Index>(frame)).data();
  for (int b : order_) {
    const BoneInfo& bi = bones_[static_cast<std::size_t>(b)];
    double* A = Q + 9 * b;
    double* pb = p + 3 * b;
    if (cached && bi.needs_cols <= fdf) {  // exact: the original's pose
      std::memcpy(A, Qo + 9 * b, 9 * sizeof(double));
      std::memcpy(pb, po + 3 * b, 3 * sizeof(double));
      continue;
    }
    double t[3] = {0, 0, 0};
    for (int k = 0; k < bi.translations; ++k) t[bi.tr_axis[k]] = row[bi.tr_col[k]];
    if (bi.parent < 0) std::memcpy(A, bi.D, 9 * sizeof(double));
    else mul33(Q + 9 * bi.parent, bi.D, A);
    for (int k = 0; k < bi.rotations; ++k) {
      const std::size_t c = static_cast<std::size_t>(bi.rot_col[k]);
      double s, co;
      if (rank_[c] < fdf) {
        s = sc_row[2 * c];
        co = sc_row[2 * c + 1];
      } else if (sc_hat_row) {
        s = sc_hat_row[2 * c];
        co = sc_hat_row[2 * c + 1];
      } else {
        const double a = static_cast<double>(row[c]) * kDeg;
        s = std::sin(a);
        co = std::cos(a);
      }
      rotate_columns(A, bi.rot_axis[k], s, co);
    }
    if (bi.parent < 0) {
      for (int r = 0; r < 3; ++r) pb[r] = t[r] + root_position_[r];
    } else {
      const double* pp = p + 3 * bi.parent;
      for (int r = 0; r < 3; ++r) pb[r] = pp[r] + A[3 * r] * bi.o[0] + A[3 * r + 1] * bi.o[1] + A[3 * r + 2] * bi.o[2];
    }
  }
}

void CachedFk::positions(const float* xhat, std::size_t fdf, JointPositions& out, std::vector<double>& scratch,
                         const double* sc_hat) const {
  const std::size_t J = bones_.size();
  scratch.resize(9 * J);
  for (std::size_t i = 0; i < n_; ++i)
    pose(xhat + i * m_, sc_.data() + i * m_ * 2, sc_hat ? sc_hat + i * m_ * 2 : nullptr, fdf, i, scratch.data(),
         out.row(static_cast<Eigen::Index>(i)).data());
}

}  // namespace bap::bapindex::impl
