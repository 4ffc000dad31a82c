#include "codecs/motion/motion.h"

namespace bap {

std::vector<Column> make_columns(const Skeleton& s, const LevelMap& levels) {
  std::vector<Column> cols;
  const int max_depth = s.max_depth();
  for (std::size_t b = 0; b < s.bones.size(); ++b) {
    const Bone& bone = s.bones[b];
    for (DofKind d : bone.dofs) {
      Column c;
      c.bone = static_cast<int>(b);
      c.dof = d;
      c.name = bone.name + "." + dof_name(d, b == 0);
      c.level = levels.level_of(bone.depth, max_depth);
      cols.push_back(std::move(c));
    }
  }
  return cols;
}

std::vector<int> Motion::levels() const {
  std::vector<int> l;
  l.reserve(columns.size());
  for (const auto& c : columns) l.push_back(c.level);
  return l;
}

}  // namespace bap
