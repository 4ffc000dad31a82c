// bapbench diff: how far apart two motions of one skeleton are, by joint position (what a user checks
// a decode with): DEF, max, p99 and RMS joint error, and the frame and joint of the max.
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <optional>

#include "bench/cli/command.h"
#include "bench/runner/distortion_json.h"
#include "bench/cli/length_unit_arg.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/metrics.h"

namespace bap::cli {
namespace {

struct DiffArgs {
  std::string a, b, skeleton;
  double source_fps = 120;
  bool json = false;
  LengthUnitArg length_unit;
};

bool is_bvh(const std::string& p) { return is_bvh_path(p); }

// Motion `path` on skeleton `s` (an AMC needs one; a BVH carries its own, which must have s's layout).
Motion read_on(const std::string& path, const Skeleton& s, const ReadOptions& ro) {
  if (!is_bvh(path)) return read_amc(path, s, ro);
  Motion m = read_bvh(path, ro);
  if (m.skeleton.layout_hash() != s.layout_hash())
    throw InputError::whole_file(path, fmt::format("its skeleton's layout is not {}'s (bones, parents, dofs)", s.source));
  return m;
}

void run_diff(const DiffArgs& a) {
  ReadOptions ro;
  ro.fps = a.source_fps;
  if (a.length_unit.given()) ro.bvh_length_unit = a.length_unit.value();
  // One skeleton for both: --skeleton, else A's own (its HIERARCHY, or the SS.asf beside it).
  Skeleton s;
  if (!a.skeleton.empty())
    s = is_bvh(a.skeleton) ? read_bvh(a.skeleton, ro).skeleton : read_asf(a.skeleton, ro);
  else
    s = is_bvh(a.a) ? read_bvh(a.a, ro).skeleton : read_asf(find_asf_for(a.a), ro);
  const Motion ma = read_on(a.a, s, ro), mb = read_on(a.b, s, ro);
  if (ma.frames() != mb.frames() || ma.dofs() != mb.dofs())
    throw InputError::whole_file(a.b, fmt::format("{} frames × {} dofs, but {} has {} × {}", mb.frames(), mb.dofs(), a.a,
                                                  ma.frames(), ma.dofs()));
  Motion on_s = ma;
  on_s.skeleton = s;
  const Distortion d = distortion(on_s, mb.X);
  const std::string joint = s.bones.at(static_cast<std::size_t>(d.max_joint)).name;
  const long long frame = static_cast<long long>(ma.first_frame + d.max_frame);
  if (a.json) {
    nlohmann::json j = {{"a", a.a},
                        {"b", a.b},
                        {"skeleton", s.source},
                        {"frames", ma.frames()},
                        {"joints", distinct_joints(s).size()},
                        {"max_frame", frame},
                        {"max_joint", joint}};
    j.update(bench::distortion_json(d));
    fmt::print("{}\n", j.dump(2));
    return;
  }
  fmt::print("{} vs {} on {}: {} frames, {} joints\n", a.a, a.b, s.source, ma.frames(), distinct_joints(s).size());
  fmt::print("DEF    {:.6f} units ({:.4f} cm), eq. 8\n", d.def, d.def_cm());
  fmt::print("max    {:.6f} units ({:.4f} cm), at frame {}, joint {}\n", d.max_error, d.max_cm(), frame, joint);
  fmt::print("p99    {:.4f} cm; RMS {:.4f} cm\n", d.p99_cm(), d.rms_cm());
}

const Registration reg(
    "diff", "compare two motions of one skeleton by FK joint positions: DEF, max (frame, joint), p99, RMS",
    [](CLI::App& sub) {
      auto a = std::make_shared<DiffArgs>();
      sub.add_option("a", a->a, "first motion (.amc or .bvh)")->required()->type_name("A")->check(existing_file("A"));
      sub.add_option("b", a->b, "second motion, same frames and dofs")->required()->type_name("B")->check(existing_file("B"));
      sub.add_option("--skeleton,--asf", a->skeleton,
                     "the skeleton both are posed on: an ASF, or a BVH file's HIERARCHY (default: A's own)")
          ->type_name("FILE")
          ->check(existing_file("--skeleton"));
      sub.add_option("--source-fps", a->source_fps, "capture rate of an AMC (it stores none)")->check(positive());
      a->length_unit.add(sub);
      sub.add_flag("--json", a->json, "print the figures as one JSON object");
      sub.callback([a] { run_diff(*a); });
    },
    32);

}  // namespace
}  // namespace bap::cli
