// bapbench_profile: decodes each default clip with each codec a fixed number of times. Under
// `valgrind --tool=callgrind --collect-atstart=no` only the decode calls are collected
// (CALLGRIND_TOGGLE_COLLECT) and each codec × clip is dumped on its own (CALLGRIND_DUMP_STATS_AT),
// so the instruction counts are deterministic. Outside valgrind it reads the perf counters instead
// (reported, never gated on). It writes a manifest CSV the `bapbench profile` command joins with
// the callgrind dumps.
#include <fmt/format.h>
#include <valgrind/callgrind.h>

#include <charconv>
#include <cstring>
#include <optional>
#include <filesystem>
#include <string>
#include <vector>

#include "codecs/codec.h"
#include "base/atomic_file.h"
#include "base/resources.h"
#include "codecs/motion/io.h"
#include "energy/counters.h"
#include "reports/csv.h"

namespace {
namespace fs = std::filesystem;

struct Args {
  fs::path data = bap::resource_path("data");
  fs::path manifest = "profile-manifest.csv";
  int reps = 3;
  std::vector<std::string> clips = {"02_03", "02_01", "16_01", "16_05", "05_02"};
  std::vector<std::string> codecs;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::size_t i = 0;
  while (i <= s.size()) {
    auto j = s.find(',', i);
    if (j == std::string::npos) j = s.size();
    if (j > i) v.push_back(s.substr(i, j - i));
    i = j + 1;
  }
  return v;
}

// A whole positive integer, or empty ("abc", "3x", "0" and "-1" are not).
std::optional<int> positive_int(const std::string& s) {
  int v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || v < 1) return std::nullopt;
  return v;
}

int usage() {
  fmt::print(stderr,
             "usage: bapbench_profile [--data DIR] [--reps N] [--clips 02_03,...] [--codecs mpeg4,...] "
             "[--manifest FILE]\n  Run it under valgrind through `bapbench profile` (scripts/ci-profile).\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    if (i + 1 >= argc) return usage();
    std::string v = argv[++i];
    if (k == "--data") a.data = v;
    else if (k == "--reps") {
      auto r = positive_int(v);
      if (!r) {
        fmt::print(stderr, "bapbench_profile: --reps: '{}' is not a positive integer\n", v);
        return 2;
      }
      a.reps = *r;
    }
    else if (k == "--clips") a.clips = split(v);
    else if (k == "--codecs") a.codecs = split(v);
    else if (k == "--manifest") a.manifest = v;
    else return usage();
  }
  if (a.codecs.empty())
    for (const auto& e : bap::codec_registry()) a.codecs.push_back(e.name);
  const bool under_valgrind = RUNNING_ON_VALGRIND;
  // Outside valgrind: real counters where the machine has them (not deterministic: never gated).
  std::unique_ptr<bap::CounterGroup> perf;
  if (!under_valgrind) perf = std::make_unique<bap::CounterGroup>(std::vector<std::string>{"cycles", "instructions"});

  bap::report::CsvTable out({"codec", "clip", "dump", "frames", "values", "compressed_bytes", "reps",
                             "perf_cycles_per_frame", "perf_cycles_source", "perf_instructions_per_frame",
                             "perf_instructions_source"});
  try {
    for (const auto& clip : a.clips) {
      const fs::path amc = a.data / (clip + ".amc");
      const bap::Motion m = bap::read_motion(amc);
      for (const auto& name : a.codecs) {
        auto codec = bap::find_codec(name).create({});
        const bap::Encoded enc = codec->encode(m);
        bap::MotionMatrix X(m.frames(), m.dofs());
        const std::string dump = name + "/" + clip;
        codec->decode(enc.bytes, X, dump);  // warm: first-touch page faults and lazy binding stay out of the count
        if (perf) perf->start();
        CALLGRIND_TOGGLE_COLLECT;
        for (int r = 0; r < a.reps; ++r) codec->decode(enc.bytes, X, dump);
        CALLGRIND_TOGGLE_COLLECT;
        if (perf) perf->stop();
        CALLGRIND_DUMP_STATS_AT(dump.c_str());
        std::string cyc, cyc_src, ins, ins_src;
        const double per = static_cast<double>(a.reps) * static_cast<double>(m.frames());
        auto fill = [&](std::size_t e, std::string& v, std::string& src) {
          if (!perf) {
            src = "unavailable:under valgrind";
            return;
          }
          const auto& ev = perf->events()[e];
          if (auto c = perf->value(e)) {
            v = fmt::format("{:.1f}", c->value / per);
            src = "measured:perf:" + ev.name;
          } else {
            src = "unavailable:perf:" + ev.name + ": " + ev.reason;
          }
        };
        fill(0, cyc, cyc_src);
        fill(1, ins, ins_src);
        out.cell(name).cell(clip).cell(dump).cell_int(m.frames()).cell_int(static_cast<long long>(m.X.size()));
        out.cell_int(static_cast<long long>(enc.bytes.size())).cell_int(a.reps);
        out.cell(cyc).cell(cyc_src).cell(ins).cell(ins_src);
        out.end_row();
      }
    }
    out.write(a.manifest);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bapbench_profile: {}\n", e.what());
    return 3;
  }
  return 0;
}
