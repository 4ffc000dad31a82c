#pragma once
// The frontier study: every registered codec swept over its frontier_grid on one clip, each point
// encoded, decoded, measured (bytes, DEF/max/p99/RMS in cm, decode cost under the runner, encode
// time) and costed (WNIC eq. 10, decode energy from RAPL or the CPU model).
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bench/runner/runner.h"
#include "bench/runner/study.h"
#include "energy/cpu_model.h"
#include "energy/wnic_model.h"
#include "reports/frontier.h"

namespace bap::bench {

struct FrontierOptions {
  double fps = 33;                   // 0: the clip's own rate
  bool reduced = false;              // the coarser grid `tables` runs
  std::vector<std::string> codecs;   // empty: every registered codec with a grid
  int encode_reps = 3;
  WnicProfile wnic;
  std::optional<CpuProfile> cpu;  // empty: modeled decode energy is unavailable, with cpu_unavailable
  std::string cpu_unavailable = "no CPU energy profile chosen";
  // --keep-going: a clip that fails to read (InputError) is reported here and left out; unset, it ends the run.
  std::function<void(const SkippedFile&)> on_skip;
};

// The grid swept for `codec`: its CodecEntry::frontier_grid, or, while bapindex/mpeg4 define none,
// the grid documented in the README (bapindex: open/closed loop × b 3..8 × byte/packed × FDF 0,6,12).
std::vector<CodecOptions> frontier_grid_of(const CodecEntry& codec, bool reduced);
// "bits=8;closed-loop=1;fdf=0"
std::string settings_label(const CodecOptions& o);

std::vector<report::FrontierPoint> frontier_clip(const ClipSpec& spec, const FrontierOptions& opt, Runner& runner,
                                                 const ProgressFn& progress = {});

// Every clip, then the Pareto sets, the equal-error table, frontier.csv/.json in `out`, and (plots)
// the pictures from scripts/plot-frontier (report::plot_frontier); `pictures` are relative to `out`.
struct FrontierRun {
  std::vector<report::FrontierPoint> points;
  std::vector<report::EqualErrorCell> table;
  std::vector<std::string> pictures;
  std::vector<SkippedFile> skipped;  // with opt.on_skip: the clips that failed to read
};
FrontierRun run_frontier(const std::vector<ClipSpec>& clips, const FrontierOptions& opt, Runner& runner,
                         const std::filesystem::path& out, bool plots, const std::string& commit,
                         const std::string& meta_json_text, const ProgressFn& progress = {});

}  // namespace bap::bench
