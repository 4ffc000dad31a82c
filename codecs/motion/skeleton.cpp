#include "codecs/motion/skeleton.h"

#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "base/checksum.h"
#include "base/error.h"
#include "codecs/motion/impl/text.h"

namespace bap {

const char* dof_name(DofKind k, bool upper) {
  static const char* lower_names[] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  static const char* upper_names[] = {"TX", "TY", "TZ", "RX", "RY", "RZ"};
  return (upper ? upper_names : lower_names)[static_cast<int>(k)];
}

std::optional<DofKind> parse_dof(std::string_view token) {
  static const char* names[] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  for (int i = 0; i < 6; ++i)
    if (impl::iequals(token, names[i])) return static_cast<DofKind>(i);
  return std::nullopt;
}

int LevelMap::level_of(int depth, int max_depth) const {
  switch (mode) {
    case Mode::depth: return depth;
    case Mode::clamp: return std::min(depth, max_level);
    case Mode::scale:
      // spreads depths 1..max_depth evenly over levels 1..max_level
      if (max_depth <= 1) return 1;
      return 1 + ((depth - 1) * (max_level - 1) + (max_depth - 1) / 2) / (max_depth - 1);
  }
  return depth;
}

std::string LevelMap::describe() const {
  switch (mode) {
    case Mode::depth: return "depth (level = hierarchy depth, root = 1)";
    case Mode::clamp: return fmt::format("clamp:{} (level = min(depth, {}), root = 1)", max_level, max_level);
    case Mode::scale:
      return fmt::format("scale:{} (depths 1..max spread evenly over levels 1..{}, root = 1)", max_level, max_level);
  }
  return "?";
}

LevelMap LevelMap::parse(const std::string& spec) {
  LevelMap m;
  auto colon = spec.find(':');
  std::string mode = spec.substr(0, colon);
  if (mode == "depth") {
    m.mode = Mode::depth;
    if (colon != std::string::npos) throw UsageError("--levels depth takes no number");
    return m;
  }
  if (mode == "clamp") m.mode = Mode::clamp;
  else if (mode == "scale") m.mode = Mode::scale;
  else throw UsageError("--levels must be depth, clamp:K or scale:K, not '" + spec + "'");
  if (colon != std::string::npos) {
    long long k;
    if (!impl::parse_int(std::string_view(spec).substr(colon + 1), k) || k < 1 || k > 64)
      throw UsageError("--levels " + mode + ":K needs K in 1..64, not '" + spec.substr(colon + 1) + "'");
    m.max_level = static_cast<int>(k);
  }
  return m;
}

int Skeleton::find_bone(std::string_view n) const {
  for (std::size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == n) return static_cast<int>(i);
  return -1;
}

int Skeleton::max_depth() const {
  int d = 0;
  for (const auto& b : bones)
    if (!b.end_site) d = std::max(d, b.depth);
  return d;
}

std::size_t Skeleton::dof_count() const {
  std::size_t n = 0;
  for (const auto& b : bones) n += b.dofs.size();
  return n;
}

std::uint64_t Skeleton::layout_hash() const {
  std::string s;
  for (const auto& b : bones) {
    if (b.end_site) continue;
    s += b.name;
    s += '/';
    s += std::to_string(b.parent);
    s += '/';
    for (auto d : b.dofs) s += dof_name(d, false);
    s += ';';
  }
  return hash64(s);
}

namespace {
// Hex floats: the exact doubles, so equal text means equal geometry.
std::string v3(const Eigen::Vector3d& v) { return fmt::format("{:a},{:a},{:a}", v.x(), v.y(), v.z()); }
// A bone's length, direction, axis and axis order: geometry_hash's text for it and its fingerprint's.
std::string bone_text(const Bone& b) {
  return fmt::format("{:a}:{}:{}:{}", b.length, v3(b.direction), v3(b.axis_deg), b.axis_order);
}
}  // namespace

std::uint64_t Skeleton::geometry_hash() const {
  std::string s = fmt::format("{:016x}|{:a}|{}|{}|", layout_hash(), metres_per_unit,
                              convention == Convention::asf ? "asf" : "bvh", root_axis_order);
  for (auto d : root_order) s += dof_name(d, false);
  s += fmt::format("|{}|{}|", v3(root_position), v3(root_orientation));
  for (const auto& b : bones)
    s += fmt::format("{}:{};", b.name, bone_text(b));
  return hash64(s);
}

std::vector<BoneGeometry> Skeleton::bone_geometry() const {
  std::vector<BoneGeometry> out;
  out.reserve(bones.size());
  for (const auto& b : bones)
    out.push_back({static_cast<float>(b.length), static_cast<std::uint16_t>(hash64(bone_text(b)) & 0xFFFF)});
  return out;
}

}  // namespace bap
