#pragma once
// One clip at one frame rate, end to end: every study row of the registry (codecs/study/study.h), its
// search and encode, decode costs under the runner's meters, and the modeled energies. Fills a
// report::ClipStudy.
#include <filesystem>
#include <functional>
#include <map>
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
  StudyParams params;     // the rows' knobs (codecs/study/study.h)
  int search_reps = 1;    // repetitions of each timed search (Table 3)
  WnicProfile wnic;
  std::optional<CpuProfile> cpu;  // empty: no profile fits this CPU, modeled CPU energy is unavailable
  std::string cpu_unavailable = "no CPU energy profile chosen";
  BusProfile bus;
  // `tables --decoder`: per codec with a decoder choice, the loop its streams are decoded (and timed)
  // with (study_decoders); a codec not listed decodes with its default.
  std::map<std::string, std::string> decoders;
  // `tables --codecs`: the rows (mpeg4, bai8, ...) or codecs (bapindex, mpeg4) whose decode is
  // timed; empty: all.
  std::vector<std::string> codecs;
  // `tables --codecs bounded-pack:max-error=0.1`: rows of these options on every clip, after the
  // registry's rows, in place of the codec's own rule (fixed_options), labelled with them.
  struct FixedRow {
    const CodecEntry* entry = nullptr;
    StudyRow row;
  };
  std::vector<FixedRow> fixed_rows;
  bool measures(const std::string& row, const std::string& codec) const {
    if (codecs.empty()) return true;
    for (const auto& c : codecs)
      if (c == row || c == codec) return true;
    return false;
  }
};

// `tables --decoder PATH`: PATH resolved for every registered codec whose decoder choice has it ("auto":
// every codec's best). UsageError when no codec has PATH, or this CPU lacks it.
std::map<std::string, std::string> study_decoders(const std::string& requested);

// The study's rows: every registry entry's, the budget row first, then in the registry's order
// (closed-loop rows left out when params.closed_loop is false). logic_error unless one row is the budget.
struct StudyRowOf {
  const CodecEntry* entry;
  const StudyRow* row;
};
std::vector<StudyRowOf> study_rows(const StudyParams& params);

// `--codecs` of `tables` and the duet (`command` names it in messages): each name a study row's label or
// a codec whose stream the study decodes, checked against the registry before any work; a codec with
// settings (`bounded-pack:max-error=0.1,1`, each value checked by its option specs) gives one
// fixed-options row per combination, labelled `bounded-pack@max-error=0.1`, timed in place of none.
struct StudyCodecs {
  std::vector<std::string> codecs;  // StudyOptions::codecs: what is timed
  std::vector<StudyOptions::FixedRow> fixed_rows;
};
StudyCodecs select_study_codecs(const std::string& text, const std::string& command);

// Called at each stage (clip, stage) for progress reporting.
using ProgressFn = std::function<void(const std::string& clip, const std::string& stage)>;

// One encoded stream: its codec, bytes and decoded reference.
struct Stream {
  std::unique_ptr<Codec> codec;
  Encoded enc;
  MotionMatrix decoded;
};

// The decodes of one clip, kept until they are timed.
struct ClipDecodes {
  struct Entry {
    std::string label;  // samples.csv codec: the study row's label
    Stream stream;
    std::size_t row;    // its index in ClipStudy::streams, where its figures go
  };
  // A row whose encoder Table 3 times: a fresh codec with the row's options, on what the row encoded.
  struct Encoder {
    std::size_t row;
    std::unique_ptr<Codec> codec;
    std::optional<Motion> input;  // empty: the clip
  };
  std::string clip;
  Motion motion;  // at the study's rate
  std::vector<Entry> entries;
  std::vector<Encoder> encoders;  // Table 3's encode times, taken in the rounds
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
