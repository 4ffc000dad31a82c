#pragma once
// `bapbench frontier` as a job: every codec over its knob grid on the selected clips at each rate,
// frontier.csv/.json, machine.json and the pictures (bench/runner/frontier.h measures the points).
#include <filesystem>
#include <string>
#include <vector>

#include "bench/runner/corpus.h"
#include "bench/runner/frontier.h"
#include "bench/runner/runner.h"
#include "reports/machine_report.h"

namespace bap::bench {

struct FrontierJob {
  std::filesystem::path out = "out/frontier";
  ClipSelection selection;
  std::vector<double> rates = {33};  // 0: the clip's own
  std::vector<CodecChoice> codecs;   // empty: every codec with a grid
  std::string codec_list;            // --codecs as given, for machine.json ("" : all)
  RunnerOptions meters;
  double min_time = 0.02;
  double max_time = 0.05;  // cap on a point's timed decode repetitions (and its warm-up), seconds
  int min_reps = 3;
  int encode_reps = 3;    // timed encodes a point (after one untimed warm-up when more than 1)
  int sample_poses = 16;  // poses a sampling repetition draws (0: sampling not measured)
  bool reduced = false, json = false, plots = true, keep_going = false;
  double time_limit = 0;  // seconds; 0: none
  std::string progress = "auto";
  std::string wnic = "paper-eq10", cpu = "auto";
  // Where and how it runs, for machine.json.
  report::BuildInfo build;
  std::string command_line;
  report::RunOptions run_options;
};

struct FrontierOutcome {
  bool cut_short = false;  // --time-limit stopped it: the caller exits kExitTimeLimit
};

// --fps: rates to resample to, comma-separated; "native" (or 0) is the clip's own. UsageError otherwise.
std::vector<double> parse_rates(const std::string& text);

// Writes everything into job.out; throws UsageError, InputError or IoError (pictures missing: after
// frontier.csv, frontier.json and machine.json are written).
FrontierOutcome run_frontier_job(const FrontierJob& job);

}  // namespace bap::bench
