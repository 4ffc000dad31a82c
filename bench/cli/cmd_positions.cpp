// bapbench positions: forward-kinematics joint positions as CSV.
#include <fmt/format.h>

#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"
#include "codecs/common/atomic_file.h"
#include "codecs/motion/kinematics.h"

namespace bap::cli {
namespace {

struct PositionsArgs {
  MotionArgs motion;
  std::string out;
};

void run_positions(const PositionsArgs& a) {
  Motion m = a.motion.load();
  ForwardKinematics fk(m.skeleton);
  JointPositions p = fk.positions(m.X);
  fmt::memory_buffer b;
  auto it = std::back_inserter(b);
  fmt::format_to(it, "frame");
  for (const auto& bone : m.skeleton.bones) fmt::format_to(it, ",{0}.x,{0}.y,{0}.z", bone.name);
  b.push_back('\n');
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    fmt::format_to(it, "{}", m.first_frame + i);
    for (Eigen::Index c = 0; c < p.cols(); ++c) fmt::format_to(it, ",{:.6f}", p(i, c));
    b.push_back('\n');
  }
  write_file_atomic(a.out, std::string_view(b.data(), b.size()));
  fmt::print("{}: {} frames × {} joints → {} (length units of {}; {:.6f} m per unit)\n", m.source, p.rows(),
             fk.joints(), a.out, m.skeleton.source, m.skeleton.metres_per_unit);
}

const Registration reg("positions", "write FK joint positions: frame,<joint>.x,<joint>.y,<joint>.z,...",
                       [](CLI::App& sub) {
                         auto a = std::make_shared<PositionsArgs>();
                         a->motion.add(sub);
                         sub.add_option("-o,--out,--output", a->out, "CSV to write")->type_name("FILE")->required();
                         sub.callback([a] { run_positions(*a); });
                       }, 20);

}  // namespace
}  // namespace bap::cli
