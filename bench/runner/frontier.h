#pragma once
// The frontier study: every registered codec swept over its frontier_grid on one clip, each point
// encoded, decoded, measured (bytes, DEF/max/p99/RMS in cm, decode cost under the runner, encode
// time) and costed (WNIC eq. 10, decode energy from RAPL or the CPU model).
#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "bench/runner/codec_list.h"
#include "bench/runner/runner.h"
#include "bench/runner/study.h"
#include "energy/cpu_model.h"
#include "energy/wnic_model.h"
#include "reports/frontier.h"

namespace bap::bench {

struct FrontierOptions {
  double fps = 33;                   // 0: the clip's own rate
  std::vector<double> rates;         // several rates in one run (0: native); empty: just `fps`
  int sample_poses = 16;             // poses a sampling repetition decodes (0: sampling not measured)
  bool reduced = false;              // the coarser grid `tables` runs
  std::vector<CodecChoice> codecs;   // empty: every registered codec with a grid; settings narrow a grid
  int encode_reps = 3;               // timed encodes; with more than 1, one untimed warm-up first
  WnicProfile wnic;
  std::optional<CpuProfile> cpu;  // empty: modeled decode energy is unavailable, with cpu_unavailable
  std::string cpu_unavailable = "no CPU energy profile chosen";
  // --keep-going: a clip that fails to read (InputError) is reported here and left out; unset, it ends the run.
  std::function<void(const SkippedFile&)> on_skip;
  // Asked before each point (--time-limit): true skips the point, and every point after it.
  std::function<bool()> stop = {};
  // run_frontier writes each clip's points as it finishes them; false: it keeps none of them in
  // FrontierRun::points either (a corpus run: memory flat in the number of clips), only the summary.
  bool keep_points = true;
};

// "bits=8;closed-loop=1;fdf=0"
std::string settings_label(const CodecOptions& o);

// `skipped` collects "clip codec settings" of the points opt.stop skipped.
std::vector<report::FrontierPoint> frontier_clip(const ClipSpec& spec, const FrontierOptions& opt, Runner& runner,
                                                 const ProgressFn& progress = {},
                                                 std::vector<std::string>* skipped = nullptr);

// Every clip, then the Pareto sets, the equal-error table and frontier.csv/.json in `out`.
struct FrontierRun {
  std::vector<report::FrontierPoint> points;  // empty unless opt.keep_points
  std::vector<report::EqualErrorCell> table;  // likewise
  // Always: how many points were written, the clips that have some (in order), the codecs, and the
  // Pareto set on max error as "clip: codec".
  std::size_t point_count = 0;
  std::vector<std::string> clips_written;
  std::set<std::string> codecs, pareto_max;
  std::vector<SkippedFile> skipped;         // with opt.on_skip: the clips that failed to read
  std::vector<std::string> skipped_clips;   // not started: opt.stop said so before them
  std::vector<std::string> skipped_points;  // "clip codec settings" inside a clip that was started
};
FrontierRun run_frontier(const std::vector<ClipSpec>& clips, const FrontierOptions& opt, Runner& runner,
                         const std::filesystem::path& out, const std::string& meta_json_text,
                         const ProgressFn& progress = {});

// The pictures of a written frontier folder (scripts/plot-frontier, gnuplot), relative to `out`.
// Never throws for a plot that fails: `failure` says why, and the CSV/JSON stay as written.
struct FrontierPictures {
  std::vector<std::string> pictures;
  std::string failure;  // empty when drawn
};
FrontierPictures plot_frontier(const std::filesystem::path& out, const std::vector<report::FrontierPoint>& points,
                               const std::string& commit);
FrontierPictures plot_frontier(const std::filesystem::path& out, const std::vector<std::string>& clips,
                               const std::string& commit);

}  // namespace bap::bench
