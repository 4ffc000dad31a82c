// bapbench encode: any registered codec, chosen by --codec, with its declared options as flags
// (bench/runner/encode_job.h encodes).
#include <memory>

#include "bench/cli/codec_option_args.h"
#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"
#include "bench/runner/encode_job.h"
#include "codecs/codec.h"
#include "base/atomic_file.h"
#include "base/error.h"

namespace bap::cli {
namespace {

struct EncodeArgs {
  MotionArgs motion;
  std::string codec = codec_registry().front().name;  // the registry's first: the paper's coder
  std::string out;
  CodecOptionArgs options;  // each passed on only when given, so codecs keep their own defaults
  bool euler_continuity = false;
  bool json = false;
};

void run_encode(const EncodeArgs& a) {
  // Every option, then the output path, before the motion is read.
  const CodecEntry& entry = find_codec(a.codec);
  auto codec = entry.create(a.options.for_codec(entry));
  const bool to_stdout = a.out == "-";
  if (!to_stdout) check_output_file(a.out, "-o");
  const Motion m = a.motion.load();
  bench::EncodeJob job{entry.name, codec.get(), a.out, a.euler_continuity, a.json};
  bench::run_encode_job(job, m);
}

const Registration encode_reg(
    "encode", "encode a motion with a codec; prints the size, ratio, DEF and max error",
    [](CLI::App& sub) {
      auto a = std::make_shared<EncodeArgs>();
      a->motion.add(sub, true, true);
      std::string names;
      for (const auto& e : codec_registry()) names += (names.empty() ? "" : ", ") + e.name;
      sub.add_option("--codec", a->codec, "codec: " + names)->type_name("NAME")->capture_default_str();
      sub.add_option("-o,--out,--output", a->out, "encoded file to write (- writes stdout; the summary then goes to stderr)")->type_name("FILE")->required();
      a->options.add(sub, false);
      sub.add_flag("--euler-continuity", a->euler_continuity,
                   "before encoding, give each frame the Euler triple nearest the previous frame's that keeps the "
                   "pose (±360°, (a+180°, 180°−b, c+180°)); any codec");
      sub.add_flag("--json", a->json, "print the summary as one JSON object");
      sub.callback([a] { run_encode(*a); });
    },
    30);

}  // namespace
}  // namespace bap::cli
