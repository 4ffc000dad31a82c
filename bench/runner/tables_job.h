#pragma once
// The main job, `bapbench tables`: Tables 1–3 and the Fig. 4–6 data for every selected clip at the
// paper's rate and the native one, the reduced frontier, summary.md, machine.json and the pictures.
#include <filesystem>
#include <string>
#include <vector>

#include "bench/runner/corpus.h"
#include "bench/runner/runner.h"
#include "bench/runner/study.h"
#include "reports/machine_report.h"

namespace bap::bench {

struct TablesJob {
  std::filesystem::path out = "out/tables";
  ClipSelection selection;
  double fps = 33;  // the paper's reduced rate; 0 skips it
  bool native = true;
  RunnerOptions meters;             // which meters (counters, RAPL, hwmon, battery) and their settings
  std::string meter_list = "perf,rapl";  // as given, for machine.json
  std::vector<std::string> events;  // empty: the default set
  int nd_step = 0, max_nd_values = 24, nd_min = 30, search_reps = 1;
  double min_time = 0.05, max_time = 0.5, target_ci = 1.0;
  int min_reps = 6, pin_cpu = -1, decode_rounds = 3;
  bool closed_loop = true, plots = false, force = false, json = false, frontier = true, keep_going = false;
  std::vector<std::string> codecs;  // the decode timings of only these codecs or streams; empty: all
  std::vector<StudyOptions::FixedRow> fixed_rows;  // --codecs NAME:OPTION=V: rows of fixed options
  std::string decoder = "auto";     // BAP-Indexing decoder loop of the timed decodes
  std::string progress = "auto";
  int threads = 0;        // OpenMP threads of the QCP searches; 0: every core
  double time_limit = 0;  // seconds; 0: none
  std::string wnic = "paper-eq10", cpu = "auto", bus = "horowitz-2014-dram";
  // Where and how it runs, for machine.json and summary.md.
  report::BuildInfo build;
  std::string command_line;
  report::RunOptions run_options;
};

struct TablesOutcome {
  bool cut_short = false;  // --time-limit stopped it: the caller exits kExitTimeLimit
};

// Writes everything into job.out; throws UsageError, InputError or IoError (plots missing: after
// every table, summary.md and machine.json are written).
TablesOutcome run_tables_job(const TablesJob& job);

}  // namespace bap::bench
