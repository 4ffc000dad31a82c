#pragma once
// A motion: an n×m float matrix X, one row per frame, one column per dof, with its skeleton.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "codecs/motion/skeleton.h"

namespace bap {

using MotionMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Column {
  std::string name;  // "root.TX", "lfemur.rx"
  int bone = 0;      // index into Skeleton::bones
  DofKind dof = DofKind::tx;
  int level = 1;     // the paper's skeleton level (LevelMap), root = 1
};

struct Motion {
  Skeleton skeleton;
  // Column order: root TX TY TZ RX RY RZ (in the root `order`), then each bone in skeleton order,
  // each with its dofs in dof order.
  std::vector<Column> columns;
  MotionMatrix X;     // n × m, angles in degrees, translations in length units
  double fps = 120.0;
  std::string source;
  int first_frame = 1;  // the frame number of row 0 in the source file

  Eigen::Index frames() const { return X.rows(); }
  Eigen::Index dofs() const { return X.cols(); }
  double duration_s() const { return fps > 0 ? static_cast<double>(X.rows()) / fps : 0.0; }
  std::vector<int> levels() const;
};

// Builds the column list for a skeleton (the order above) with levels from `levels`.
std::vector<Column> make_columns(const Skeleton& s, const LevelMap& levels = {});

}  // namespace bap
