// bapbench tables: the main job's options (bench/runner/tables_job.h runs it).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <string>
#include <vector>

#include "bench/cli/build_info.h"
#include "bench/cli/command.h"
#include "bench/runner/study.h"
#include "bench/cli/run_args.h"
#include "bench/runner/codec_list.h"
#include "bench/runner/run_record.h"
#include "bench/runner/tables_job.h"
#include "base/atomic_file.h"
#include "base/error.h"

namespace bap::cli {
namespace {

struct TablesArgs {
  bench::TablesJob job;  // the options with their defaults
  CorpusArgs corpus;
  MeterArgs meters;
  ProfileArgs profiles;
  std::string out = "out/tables", events, codecs;
};

void run_tables(const TablesArgs& a, CLI::App& sub) {
  bench::TablesJob job = a.job;
  // Names first (a typo is a usage error, not a run of n/a cells), then the clips.
  bench::StudyCodecs chosen = bench::select_study_codecs(a.codecs, "tables");
  job.codecs = std::move(chosen.codecs);
  job.fixed_rows = std::move(chosen.fixed_rows);
  check_output_folder(a.out, "--out");
  job.selection = a.corpus.select();
  a.meters.apply(job.meters);
  job.meter_list = a.meters.meters;
  job.events = bench::split_list(a.events);
  job.wnic = a.profiles.wnic;
  job.cpu = a.profiles.cpu;
  job.keep_going = a.corpus.keep_going;
  job.out = a.out;
  job.build = build_info();
  job.command_line = command_line();
  job.run_options = options_of(sub);
  if (bench::run_tables_job(job).cut_short) set_exit_code(kExitTimeLimit);
}

const Registration reg(
    "tables", "reproduce Tables 1–3 and the Fig. 4–6 data on the default clips (33 fps and native)",
    [](CLI::App& sub) {
      auto a = std::make_shared<TablesArgs>();
      a->corpus.add(sub);
      add_out_option(sub, a->out);
      sub.add_option("--fps", a->job.fps, "the paper's reduced rate; 0 skips it")->check(non_negative())->capture_default_str();
      sub.add_flag("!--no-native", a->job.native, "skip the native-rate run");
      a->meters.add(sub);
      sub.add_option("--events", a->events, "perf events (default: cycles,instructions,cache-misses,branch-misses,...); "
                                            "an unknown name is a usage error")->type_name("LIST");
      sub.add_option("--nd-min", a->job.nd_min, "smallest nd searched")->check(positive())->capture_default_str();
      sub.add_option("--nd-step", a->job.nd_step, "nd step of the grid; 0 = auto (≤ --max-nd-values values)")
          ->check(non_negative())->capture_default_str();
      sub.add_option("--max-nd-values", a->job.max_nd_values, "auto nd step: at most this many nd values")
          ->check(positive())->capture_default_str();
      sub.add_option("--search-reps", a->job.search_reps, "repetitions of the timed QCP search")->check(positive())->capture_default_str();
      sub.add_option("--min-time", a->job.min_time, "seconds of timed decode repetitions per measurement")
          ->check(non_negative())->capture_default_str();
      sub.add_option("--min-reps", a->job.min_reps, "minimum timed repetitions (with --min-time, not both 0)")
          ->check(non_negative())->capture_default_str();
      sub.add_option("--max-time", a->job.max_time,
                     "per-measurement cap (seconds of timed repetitions) when the median's CI stays wider than --target-ci")
          ->capture_default_str();
      sub.add_option("--target-ci", a->job.target_ci,
                     "stop repeating once the median's 95 % confidence half-width is within this % of the median")
          ->capture_default_str();
      sub.add_option("--decode-rounds", a->job.decode_rounds,
                     "time each batch of up to 8 clips' decodes in this many rounds (clip 1, 2, ..., then again), "
                     "sharing --min-reps, --min-time and --max-time, and pool the samples")
          ->check(positive())->capture_default_str();
      sub.add_option("--pin-cpu", a->job.pin_cpu, "CPU the timed thread runs on (-1: the one it is on, -2: do not pin)")
          ->capture_default_str();
      sub.add_flag("!--no-closed-loop", a->job.closed_loop, "skip the closed-loop columns of Table 2");
      sub.add_flag("--plots", a->job.plots, "render PNG/SVG with scripts/plot (gnuplot)");
      sub.add_flag("!--no-frontier", a->job.frontier, "skip the reduced frontier (bapbench frontier --reduced)");
      sub.add_flag("--force", a->job.force, "write into a folder that holds another commit's results");
      sub.add_option("--codecs", a->codecs, "time the decode of only these codecs or streams (bapindex, mpeg4, mpeg4-fast, "
                                            "bai8, bai_packed, bai_closed, bounded-rans, bounded-pack; comma-separated; "
                                            "default all); a codec with settings adds a Table 2 row of those options "
                                            "in place of its own rule, one per value, labelled with them: "
                                            "bounded-pack:max-error=0.1,1 times rows bounded-pack@max-error=0.1 "
                                            "and bounded-pack@max-error=1")->type_name("LIST");
      sub.add_option("--decoder", a->job.decoder,
                     "decoder loop of the timed decodes, for every codec that has it: scalar | avx2 | avx512 (x86-64) | neon "
                     "(aarch64) | auto (the widest this CPU runs); in machine.json and summary.md")
          ->capture_default_str();
      sub.add_option("--threads", a->job.threads, "OpenMP threads of the QCP searches (0: every core); in machine.json")
          ->check(non_negative())->capture_default_str();
      add_progress_option(sub, a->job.progress);
      add_time_limit_option(sub, a->job.time_limit);
      sub.add_flag("--json", a->job.json, "print what was written (folders, clips, meters, plots) as JSON on stdout");
      a->profiles.add(sub);
      sub.add_option("--bus-profile", a->job.bus, "bus energy profile")->type_name("NAME|FILE")->capture_default_str();
      sub.callback([a, &sub] { run_tables(*a, sub); });
    },
    50);

}  // namespace
}  // namespace bap::cli
