#include "bench/runner/encode_job.h"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "base/atomic_file.h"
#include "bench/runner/distortion_json.h"
#include "codecs/motion/euler.h"
#include "codecs/motion/metrics.h"

namespace bap::bench {

void run_encode_job(const EncodeJob& job, const Motion& m) {
  const bool to_stdout = job.out == "-";
  // The codec sees the continuous triples; DEF and max error compare against the motion as read.
  const Motion coded = job.euler_continuity ? euler_continuous(m) : m;
  auto t0 = std::chrono::steady_clock::now();
  Encoded enc = job.codec->encode(coded);
  auto t1 = std::chrono::steady_clock::now();
  MotionMatrix back(m.frames(), m.dofs());
  job.codec->decode(enc.bytes, back, job.out);
  if (to_stdout)
    write_stdout(enc.bytes);
  else
    write_file_atomic(job.out, enc.bytes);
  Distortion d = distortion(m, back);
  const double raw = 4.0 * static_cast<double>(m.frames() * m.dofs());
  const double encode_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const std::vector<std::string> report = job.codec->encode_report(coded);
  // With the stream on stdout, the summary goes to stderr.
  std::FILE* say = to_stdout ? stderr : stdout;
  if (job.json) {
    nlohmann::json j = {{"input", m.source},
                        {"output", job.out},
                        {"codec", job.codec_name},
                        {"settings", job.codec->describe()},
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
  fmt::print(say, "{} → {} ({} {})\n", m.source, job.out, job.codec_name, job.codec->describe());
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


}  // namespace bap::bench
