// bapbench info: what a motion file holds.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"

namespace bap::cli {
namespace {

struct InfoArgs {
  MotionArgs motion;
  bool json = false;
};

nlohmann::json info_json(const Motion& m, const MotionArgs& args, const std::string& origin) {
  const Skeleton& s = m.skeleton;
  nlohmann::json cols = nlohmann::json::array();
  for (std::size_t c = 0; c < m.columns.size(); ++c) {
    const Column& col = m.columns[c];
    const Bone& b = s.bones[static_cast<std::size_t>(col.bone)];
    cols.push_back({{"column", c}, {"name", col.name}, {"bone", b.name}, {"dof", dof_name(col.dof, col.bone == 0)},
                    {"depth", b.depth}, {"level", col.level}});
  }
  return {{"file", m.source},
          {"skeleton", s.source},
          {"convention", s.convention == Skeleton::Convention::asf ? "ASF" : "BVH"},
          {"frames", m.frames()},
          {"fps", m.fps},
          {"duration_s", m.duration_s()},
          {"dofs", m.dofs()},
          {"joints", s.bones.size()},
          {"depth", s.max_depth()},
          {"levels", LevelMap::parse(args.levels).describe()},
          {"length_unit", s.unit_name},
          {"metres_per_unit", s.metres_per_unit},
          {"length_unit_origin", origin},
          {"angle_unit", s.angle_in_degrees ? "deg" : "rad"},
          {"raw_bytes", 4 * m.dofs() * m.frames()},
          {"columns", cols}};
}

void run_info(const InfoArgs& a) {
  const MotionArgs& args = a.motion;
  Motion m = args.load();
  const Skeleton& s = m.skeleton;
  std::string origin;
  switch (s.unit_origin) {
    case Skeleton::UnitOrigin::file: origin = "from the ASF's :units length " + fmt::format("{}", s.length_unit); break;
    case Skeleton::UnitOrigin::stated: origin = "stated by --length-unit"; break;
    case Skeleton::UnitOrigin::assumed:
      origin = "assumed: BVH stores no unit, CMU's conversions keep inches/0.45; --length-unit states it";
      break;
  }
  if (a.json) {
    fmt::print("{}\n", info_json(m, args, origin).dump(2));
    return;
  }
  fmt::print("file      {}\n", m.source);
  fmt::print("skeleton  {} ({} convention)\n", s.source, s.convention == Skeleton::Convention::asf ? "ASF" : "BVH");
  fmt::print("frames    {}\n", m.frames());
  fmt::print("fps       {}{}\n", m.fps,
             s.convention == Skeleton::Convention::asf && args.fps == 0 ? " (AMC stores none: --source-fps)" : "");
  fmt::print("duration  {:.3f} s\n", m.duration_s());
  fmt::print("m         {} dof\n", m.dofs());
  fmt::print("joints    {}\n", s.bones.size());
  fmt::print("depth     {} (hierarchy, root = 1)\n", s.max_depth());
  fmt::print("levels    {}\n", LevelMap::parse(args.levels).describe());
  fmt::print("units     length {} = {:.6f} m ({}), angle {}\n", s.unit_name, s.metres_per_unit, origin,
             s.angle_in_degrees ? "deg" : "rad");
  fmt::print("raw size  {} bytes (4·m·n)\n", 4 * m.dofs() * m.frames());
  fmt::print("\n{:>4}  {:<14} {:<12} {:>4} {:>5} {:>5}\n", "col", "column", "bone", "dof", "depth", "level");
  for (std::size_t c = 0; c < m.columns.size(); ++c) {
    const Column& col = m.columns[c];
    const Bone& b = s.bones[static_cast<std::size_t>(col.bone)];
    fmt::print("{:>4}  {:<14} {:<12} {:>4} {:>5} {:>5}\n", c, col.name, b.name, dof_name(col.dof, col.bone == 0),
               b.depth, col.level);
  }
}

const Registration reg("info", "print frames, fps, duration, m, joints and the columns with bone, dof and level",
                       [](CLI::App& sub) {
                         auto args = std::make_shared<InfoArgs>();
                         args->motion.add(sub);
                         sub.add_flag("--json", args->json, "print it as one JSON object");
                         sub.callback([args] { run_info(*args); });
                       }, 10);

}  // namespace
}  // namespace bap::cli
