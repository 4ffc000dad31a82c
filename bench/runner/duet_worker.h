#pragma once
// The worker side of `bapbench duet`: one process that prepares its clips once (as `tables` does: the
// encodes, QCP searches and equal-size bounds of bench/runner/study), then times short batches of one
// cell on request, over a line protocol on stdin/stdout (docs/measuring.md#duet-timing):
//
//   worker → hello bapbench-duet 1 <commit>
//            cell <key> <folder> <clip> <motion> <codec> <measure> <unit> <meter>   (one per cell)
//            ready <cells>
//   coord. → calibrate <key> <rep_seconds>            worker → calls <n> <seconds of one repetition>
//            pin <cpu>                                worker → pinned <cpu>
//            batch <key> <calls> <reps> <placement>   worker → ok <reps> <v1> ... <vn> state <running> <load> <invol>
//            quit                                     worker → bye (and exits 0)
//   any error → error <text>, and the worker exits 1.
//
// Values are thread CPU time per unit of the cell (ns per decoded frame or sampled pose, ms per encode or
// search); '-' for a state figure that could not be read.
#include <cstddef>
#include <functional>
#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "bench/runner/corpus.h"
#include "bench/runner/study.h"

namespace bap::bench {

struct DuetWorkerOptions {
  std::vector<ClipSpec> clips;
  double fps = 33;     // 0: no reduced-rate folder
  bool native = true;  // the native-rate folder
  std::vector<std::string> codecs;  // as tables --codecs: streams or codecs; empty: all
  std::vector<StudyOptions::FixedRow> fixed_rows;  // as tables --codecs NAME:OPTION=V
  std::string decoder = "auto";     // BAP-Indexing's decoder loop of the bai streams (tables --decoder)
  // Every decoder loop this CPU runs of every codec that has several, each as its own decode cell
  // ("bai8@avx2"), besides the stream's own.
  bool decoder_paths = false;
  std::set<std::string> kinds{"decode", "sample", "encode", "search"};
  int pin_cpu = -2;  // -2: not pinned
  int sample_poses = 16;
};

struct DuetCell {
  std::string key;  // folder/clip/codec/measure, whitespace replaced
  std::string folder, clip, motion, codec, measure, unit, meter;
  double units_per_call = 1;            // frames or poses per call; 1 for encodes and searches
  double unit_scale = 1;                // ns → the cell's unit (1e-6 for ms)
  std::function<void(std::size_t placement)> call;   // one call at placement p (decode input/output copies)
  std::function<void(std::size_t placement)> check;  // throws when the last call's output is wrong
};

class DuetWorker {
 public:
  explicit DuetWorker(const DuetWorkerOptions& options, const ProgressFn& progress = {});
  ~DuetWorker();
  const std::vector<DuetCell>& cells() const { return cells_; }
  const DuetCell& cell(const std::string& key) const;  // throws UsageError for an unknown key
  // Calls per repetition so that one lasts about rep_seconds of thread CPU time (at least 1).
  std::size_t calibrate(const std::string& key, double rep_seconds);
  struct Batch {
    std::vector<double> values;  // per repetition, in the cell's unit
    std::optional<double> running_tasks, load_1min, involuntary_switches;
  };
  Batch batch(const std::string& key, std::size_t calls, std::size_t reps, std::size_t placement);
  static constexpr std::size_t kPlacements = 4;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<DuetCell> cells_;
};

// Prints the greeting and cell list, then answers requests until `quit` or the end of input. Returns the
// exit status: 0 after quit, 1 after an error (reported as `error <text>` on out).
int serve_duet_worker(DuetWorker& worker, const std::string& commit, std::istream& in, std::ostream& out);

}  // namespace bap::bench
