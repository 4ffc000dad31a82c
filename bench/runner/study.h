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
#include "codecs/codec.h"
#include "codecs/motion/motion.h"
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

// One encoded stream: its codec, bytes and decoded reference.
struct Stream {
  std::unique_ptr<Codec> codec;
  Encoded enc;
  MotionMatrix decoded;
};

// The decodes of one clip, kept until they are timed.
struct ClipDecodes {
  struct Entry {
    std::string label;  // samples.csv codec: mpeg4, mpeg4-fast, bai8, ...
    Stream stream;
    report::DecodeCost report::ClipStudy::*cost;  // where its figures go
  };
  std::string clip;
  Motion motion;  // at the study's rate
  std::vector<Entry> entries;
  std::unique_ptr<Codec> mpeg4_encoder, bai8_encoder;  // Table 3's encode times, taken in the rounds
};

struct PreparedClip {
  report::ClipStudy study;  // everything but the decode costs
  std::unique_ptr<ClipDecodes> decodes;
};

// Everything of one clip but the timing of its decodes.
PreparedClip prepare_clip(const ClipSpec& spec, const StudyOptions& opt, const ProgressFn& progress = {});

// Times the decodes of a batch of clips in `rounds` rounds (clip 1, 2, ..., then clip 1, 2, ... again),
// each an interleaved group with the speed probe and its share of the repetitions, and pools each
// decode's samples over the rounds. Measured on a 2-core VM, one clip's decode cost moves by 5.7 % (rms)
// between moments seconds apart within one run, as much as between runs (7 %): pooling 3 moments took
// the run-to-run spread of the medians to 2.8 % and lets the confidence intervals see the moments'
// spread. Fills the decode-cost fields of each clip's study.
void measure_decode_rounds(std::vector<PreparedClip>& clips, const StudyOptions& opt, Runner& runner, int rounds,
                           const ProgressFn& progress = {});

// prepare_clip and measure_decode_rounds for one clip.
report::ClipStudy study_clip(const ClipSpec& spec, const StudyOptions& opt, Runner& runner,
                             const ProgressFn& progress = {}, int rounds = 3);

}  // namespace bap::bench
