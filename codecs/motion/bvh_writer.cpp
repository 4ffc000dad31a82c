// BVH writer: the HIERARCHY from a BVH skeleton (joints, channels, End Sites) and the MOTION rows,
// with enough digits that reading it back gives the same floats and offsets within 1e-15.
#include <fmt/format.h>

#include "base/error.h"
#include "codecs/motion/io.h"

namespace bap {
namespace {

const char* bvh_channel_name(DofKind d) {
  switch (d) {
    case DofKind::tx: return "Xposition";
    case DofKind::ty: return "Yposition";
    case DofKind::tz: return "Zposition";
    case DofKind::rx: return "Xrotation";
    case DofKind::ry: return "Yrotation";
    case DofKind::rz: return "Zrotation";
  }
  return "?";
}

void write_joint(std::string& o, const Skeleton& s, int b, int indent) {
  const Bone& bone = s.bones[static_cast<std::size_t>(b)];
  const std::string pad(static_cast<std::size_t>(indent), '\t');
  const Eigen::Vector3d off = bone.length * bone.direction;
  if (bone.end_site) {
    o += fmt::format("{}End Site\n{}{{\n{}\tOFFSET {:.15g} {:.15g} {:.15g}\n{}}}\n", pad, pad, pad, off.x(), off.y(),
                     off.z(), pad);
    return;
  }
  o += fmt::format("{}{} {}\n{}{{\n", pad, bone.parent < 0 ? "ROOT" : "JOINT", bone.name, pad);
  o += fmt::format("{}\tOFFSET {:.15g} {:.15g} {:.15g}\n", pad, off.x(), off.y(), off.z());
  o += fmt::format("{}\tCHANNELS {}", pad, bone.dofs.size());
  for (DofKind d : bone.dofs) o += fmt::format(" {}", bvh_channel_name(d));
  o += "\n";
  for (int c : bone.children) write_joint(o, s, c, indent + 1);
  o += pad + "}\n";
}

}  // namespace

std::string format_bvh(const Motion& m) {
  const Skeleton& s = m.skeleton;
  if (s.convention != Skeleton::Convention::bvh || s.bones.empty())
    throw UsageError(fmt::format("{}: BVH output needs a BVH skeleton (this one is {})", m.source,
                                 s.convention == Skeleton::Convention::asf ? "an ASF" : "empty"));
  if (!(m.fps > 0)) throw UsageError(fmt::format("{}: BVH output needs a positive frame rate", m.source));
  std::string o = "HIERARCHY\n";
  write_joint(o, s, 0, 0);
  o += fmt::format("MOTION\nFrames: {}\nFrame Time: {:.9g}\n", m.frames(), 1.0 / m.fps);
  for (Eigen::Index i = 0; i < m.frames(); ++i) {
    for (Eigen::Index c = 0; c < m.dofs(); ++c) {
      if (c) o += ' ';
      o += fmt::format("{:.9g}", m.X(i, c));
    }
    o += "\n";
  }
  return o;
}

void write_bvh(const std::filesystem::path& path, const Motion& m) {
  write_file_atomic(path, format_bvh(m));
}

}  // namespace bap
