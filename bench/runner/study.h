#pragma once
// One clip at one frame rate, end to end: both codecs, the QCP searches, decode costs under the
// runner's meters, and the modeled energies. Fills a report::ClipStudy.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bench/runner/corpus.h"
#include "bench/runner/runner.h"
#include "energy/bus_model.h"
#include "energy/cpu_model.h"
#include "energy/wnic_model.h"
#include "reports/study.h"

namespace bap::bench {

struct StudyOptions {
  double fps = 33;        // 0: the clip's own rate
  int nd_min = 30;
  int nd_step = 0;        // 0: auto, so that at most max_nd_values values of nd are searched
  int max_nd_values = 24;
  std::vector<int> packed_bits{4, 5, 6, 7, 8};
  bool closed_loop = true;
  bool euler_continuity = true;  // the closed-loop search codes euler_continuous(motion) (codecs/motion/euler.h)
  std::vector<double> curve_f;  // Fig. 5 budgets; default 0.02..0.60
  int search_reps = 1;
  WnicProfile wnic;
  std::optional<CpuProfile> cpu;  // empty: no profile fits this CPU, modeled CPU energy is unavailable
  std::string cpu_unavailable = "no CPU energy profile chosen";
  BusProfile bus;
  // `tables --decoder`: the BAP-Indexing decoder loop the bai streams are decoded (and timed) with.
  std::string bapindex_decoder = "auto";
  // `tables --codecs`: the streams (mpeg4, bai8, ...) or codecs (bapindex, mpeg4) whose decode is
  // timed; empty: all.
  std::vector<std::string> codecs;
  bool measures(const std::string& stream, const std::string& codec) const {
    if (codecs.empty()) return true;
    for (const auto& c : codecs)
      if (c == stream || c == codec) return true;
    return false;
  }
};

// Called at each stage (clip, stage) for progress reporting.
using ProgressFn = std::function<void(const std::string& clip, const std::string& stage)>;

// The nd step the search uses for n frames (documented in the README).
int auto_nd_step(std::size_t n, int nd_min, int max_nd_values);

report::ClipStudy study_clip(const ClipSpec& spec, const StudyOptions& opt, Runner& runner,
                             const ProgressFn& progress = {});

}  // namespace bap::bench
