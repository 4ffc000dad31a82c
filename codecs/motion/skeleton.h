#pragma once
// The skeleton: ASF units, the root, the bones and the hierarchy (BVH skeletons map onto the same type).
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string_view>
#include <optional>
#include <string>
#include <vector>

namespace bap {

// One degree of freedom: a translation or a rotation about a local axis.
enum class DofKind : std::uint8_t { tx, ty, tz, rx, ry, rz };

const char* dof_name(DofKind k, bool upper);  // "rx" / "RX"
std::optional<DofKind> parse_dof(std::string_view token);  // case-insensitive tx..rz
inline bool is_rotation(DofKind k) { return k >= DofKind::rx; }
inline int dof_axis(DofKind k) { return static_cast<int>(k) % 3; }  // 0 = x, 1 = y, 2 = z

struct Limit {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
};

struct Bone {
  int id = 0;                        // ASF id (root = 0)
  std::string name;
  Eigen::Vector3d direction{0, 0, 0};  // unit vector in the world frame at rest (ASF), or the BVH offset direction
  double length = 0;                 // in length units
  Eigen::Vector3d axis_deg{0, 0, 0};   // ASF `axis` angles, degrees
  std::string axis_order = "XYZ";    // the order the axis angles are given in
  std::vector<DofKind> dofs;         // in the order the motion file gives them
  std::vector<Limit> limits;         // one per dof (infinite when absent)
  int parent = -1;                   // index into Skeleton::bones; -1 for the root
  std::vector<int> children;
  int depth = 1;                     // root = 1, its children 2, ...
  bool end_site = false;             // a BVH End Site: a point at its OFFSET, no channels, no children
};

// How hierarchy depths become the paper's skeleton levels (1..6). The choice is printed by `info`.
struct LevelMap {
  enum class Mode { depth, clamp, scale };
  Mode mode = Mode::clamp;
  int max_level = 6;

  int level_of(int depth, int max_depth) const;
  std::string describe() const;                  // e.g. "clamp:6 (level = min(depth, 6))"
  static LevelMap parse(const std::string& spec);  // "depth", "clamp:6", "scale:6"; throws UsageError
};

// One bone's geometry as the bounded streams carry it (codecs/bounded/FORMAT.md): enough to name the
// first bone that differs and both lengths, where the geometry hash only says that one does.
struct BoneGeometry {
  float length = 0;               // the exact double, rounded to float
  std::uint16_t fingerprint = 0;  // low 16 bits of hash64 of its exact length, direction, axis, axis order
  bool operator==(const BoneGeometry&) const = default;
};

struct Skeleton {
  std::string name;
  std::string source;  // the file it came from
  // :units (ASF); BVH gives angle deg, length 1
  double mass = 1.0;
  double length_unit = 1.0;
  bool angle_in_degrees = true;
  // :root
  std::vector<DofKind> root_order;  // e.g. TX TY TZ RX RY RZ
  std::string root_axis_order = "XYZ";
  Eigen::Vector3d root_position{0, 0, 0};
  Eigen::Vector3d root_orientation{0, 0, 0};  // degrees
  // bones[0] is the root; the rest in file order (ASF :bonedata / BVH depth-first)
  std::vector<Bone> bones;

  int find_bone(std::string_view name) const;  // -1 when absent
  int max_depth() const;  // over joints (End Sites are not levels)
  std::size_t dof_count() const;  // sum of dofs over all bones, root included (CMU: 62)
  // How bones compose (kinematics.h): ASF bones rotate their own segment, R = R_parent·C·M·C⁻¹;
  // BVH joints offset from their parent, p = p_parent + R_parent·offset, R = R_parent·M.
  enum class Convention { asf, bvh };
  Convention convention = Convention::asf;
  // metres per length unit: CMU ASF 0.0254/0.45 (inches scaled by `length 0.45`); BVH: as given
  double metres_per_unit = 0.0254 / 0.45;
  // Where metres_per_unit came from: the ASF's :units; a BVH's --length-unit; or, for a BVH without one,
  // assumed (BVH stores no unit; CMU's conversions keep the ASF's inches/0.45).
  enum class UnitOrigin { file, stated, assumed };
  UnitOrigin unit_origin = UnitOrigin::file;
  std::string unit_name = "inch/0.45";  // "cm", "m", "inch", "0.001 m", or the ASF's "inch/<length>"
  // A hash of the bone names, parents and dof layout (not the lengths, not the End Sites): a decoded
  // file can be matched to a skeleton of the same layout.
  std::uint64_t layout_hash() const;
  // The layout hash and the geometry FK reads: units, root order and rest pose, each bone's length,
  // direction, axis and axis order (exact doubles). Two skeletons with equal geometry hashes put every
  // joint in the same place for the same angles, so a bound verified on one holds on the other.
  std::uint64_t geometry_hash() const;
  // One record per bone, in bone order (root and End Sites included), from the text geometry_hash reads.
  std::vector<BoneGeometry> bone_geometry() const;
};

}  // namespace bap
