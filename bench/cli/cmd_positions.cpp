// bapbench positions: forward-kinematics joint positions as CSV.
#include <fmt/format.h>

#include <cstdio>
#include <span>

#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"
#include "base/atomic_file.h"
#include "codecs/motion/kinematics.h"
#include "reports/csv.h"

namespace bap::cli {
namespace {

struct PositionsArgs {
  MotionArgs motion;
  std::string out;
};

void run_positions(const PositionsArgs& a) {
  const bool to_stdout = a.out == "-";
  if (!to_stdout) check_output_file(a.out, "-o");
  Motion m = a.motion.load();
  ForwardKinematics fk(m.skeleton);
  JointPositions p = fk.positions(m.X);
  // Positions in the skeleton's length units (the _units suffix); the summary line gives metres per unit.
  std::vector<std::string> header{"frame"};
  for (const auto& bone : m.skeleton.bones)
    for (const char* axis : {".x_units", ".y_units", ".z_units"}) header.push_back(bone.name + axis);
  report::CsvTable t(header);
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    t.cell_int(m.first_frame + i);
    for (Eigen::Index c = 0; c < p.cols(); ++c) t.cell(static_cast<double>(p(i, c)), 6);
    t.end_row();
  }
  if (to_stdout) {
    const std::string csv = t.to_string();
    write_stdout(std::as_bytes(std::span(csv.data(), csv.size())));
  } else {
    t.write(a.out);
  }
  fmt::print(to_stdout ? stderr : stdout, "{}: {} frames × {} joints → {} (length units of {}; {:.6f} m per unit)\n", m.source, p.rows(),
             fk.joints(), a.out, m.skeleton.source, m.skeleton.metres_per_unit);
}

const Registration reg("positions", "write FK joint positions (skeleton length units): frame,<joint>.x_units,<joint>.y_units,<joint>.z_units,...",
                       [](CLI::App& sub) {
                         auto a = std::make_shared<PositionsArgs>();
                         a->motion.add(sub, true, true);
                         sub.add_option("-o,--out,--output", a->out, "CSV to write (- writes stdout; the summary then goes to stderr)")->type_name("FILE")->required();
                         sub.callback([a] { run_positions(*a); });
                       }, 20);

}  // namespace
}  // namespace bap::cli
