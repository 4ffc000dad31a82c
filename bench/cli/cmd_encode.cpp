// bapbench encode: any registered codec, chosen by --codec, with its declared options as flags.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "bench/cli/codec_option_args.h"
#include "bench/cli/command.h"
#include "bench/cli/distortion_json.h"
#include "bench/cli/motion_args.h"
#include "codecs/codec.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "codecs/motion/euler.h"
#include "codecs/motion/metrics.h"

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
  Motion m = a.motion.load();
  // The codec sees the continuous triples; DEF and max error compare against the motion as read.
  const Motion coded = a.euler_continuity ? euler_continuous(m) : m;
  auto t0 = std::chrono::steady_clock::now();
  Encoded enc = codec->encode(coded);
  auto t1 = std::chrono::steady_clock::now();
  MotionMatrix back(m.frames(), m.dofs());
  codec->decode(enc.bytes, back, a.out);
  if (to_stdout)
    write_stdout(enc.bytes);
  else
    write_file_atomic(a.out, enc.bytes);
  Distortion d = distortion(m, back);
  const double raw = 4.0 * static_cast<double>(m.frames() * m.dofs());
  const double encode_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const std::vector<std::string> report = codec->encode_report(coded);
  // With the stream on stdout, the summary goes to stderr.
  std::FILE* say = to_stdout ? stderr : stdout;
  if (a.json) {
    nlohmann::json j = {{"input", m.source},
                        {"output", a.out},
                        {"codec", entry.name},
                        {"settings", codec->describe()},
                        {"frames", m.frames()},
                        {"fps", m.fps},
                        {"dofs", m.dofs()},
                        {"bytes", enc.bytes.size()},
                        {"size_bytes",
                         {{"header", enc.size.header},
                          {"tables", enc.size.tables},
                          {"float_columns", enc.size.float_columns},
                          {"payload", enc.size.payload},
                          {"trailer", enc.size.trailer}}},
                        {"raw_bytes", static_cast<std::size_t>(raw)},
                        {"ratio", static_cast<double>(enc.bytes.size()) / raw},
                        {"encode_ms", encode_ms},
                        {"codec_report", report}};
    j.update(distortion_json(d));
    fmt::print(say, "{}\n", j.dump(2));
    return;
  }
  fmt::print(say, "{} → {} ({} {})\n", m.source, a.out, entry.name, codec->describe());
  fmt::print(say, "frames {} at {} fps, m = {}\n", m.frames(), m.fps, m.dofs());
  fmt::print(say, "size   {} bytes (header {}, tables {}, float columns {}, payload {}, trailer {})\n", enc.bytes.size(),
             enc.size.header, enc.size.tables, enc.size.float_columns, enc.size.payload, enc.size.trailer);
  fmt::print(say, "ratio  {:.4f} of raw {} bytes ({:.2f}:1)\n", static_cast<double>(enc.bytes.size()) / raw,
             static_cast<std::size_t>(raw), raw / static_cast<double>(enc.bytes.size()));
  for (const auto& line : report) fmt::print(say, "{}\n", line);
  fmt::print(say, "DEF    {:.6f} units ({:.4f} cm), eq. 8\n", d.def, d.def_cm());
  fmt::print(say, "max    {:.6f} units ({:.4f} cm) per joint; p99 {:.4f} cm; RMS {:.4f} cm\n", d.max_error, d.max_cm(),
             d.p99_cm(), d.rms_cm());
  fmt::print(say, "time   {:.3f} ms to encode (steady_clock, one run)\n", encode_ms);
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
