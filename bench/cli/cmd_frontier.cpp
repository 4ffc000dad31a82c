// bapbench frontier: the options of every codec over its whole knob range (bench/runner/frontier_job.h runs it).
#include <memory>

#include "bench/cli/build_info.h"
#include "bench/cli/command.h"
#include "bench/cli/run_args.h"
#include "bench/runner/codec_list.h"
#include "bench/runner/frontier_job.h"
#include "base/atomic_file.h"

namespace bap::cli {
namespace {

struct FrontierArgs {
  CorpusArgs corpus;
  MeterArgs meters;
  ProfileArgs profiles;
  std::string out = "out/frontier", codecs;
  std::string fps = "33";  // "33", "native", "33,native", ...
  bench::FrontierJob job;  // the options with their defaults
};

void run(const FrontierArgs& a, const report::RunOptions& run_options) {
  // Every option before the clips are read, and the output folder before anything is made.
  bench::FrontierJob job = a.job;
  job.rates = bench::parse_rates(a.fps);
  job.codecs = bench::parse_codec_list(a.codecs, "--codecs");
  job.codec_list = a.codecs;
  check_output_folder(a.out, "--out");
  job.out = a.out;
  job.selection = a.corpus.select();
  job.keep_going = a.corpus.keep_going;
  a.meters.apply(job.meters);
  job.wnic = a.profiles.wnic;
  job.cpu = a.profiles.cpu;
  job.build = build_info();
  job.command_line = command_line();
  job.run_options = run_options;
  if (bench::run_frontier_job(job).cut_short) set_exit_code(kExitTimeLimit);
}

const Registration reg(
    "frontier", "every codec over its knob grid: bytes, DEF/max/p99/RMS error, decode cost and energies, Pareto sets",
    [](CLI::App& sub) {
      auto a = std::make_shared<FrontierArgs>();
      a->corpus.add(sub);
      sub.add_option("--codecs", a->codecs,
                     "only these codecs (comma-separated; default: all), each with settings in place of its sweep: "
                     "quant-zstd:level=1,3,19, bounded-pack:max-error=0.1,1:block=8,16")
          ->type_name("LIST");
      add_out_option(sub, a->out);
      sub.add_option("--fps", a->fps,
                     "frame rates to resample to, comma-separated; native (or 0) = the clip's own, e.g. 33,native")
          ->type_name("LIST")
          ->capture_default_str();
      sub.add_flag("--reduced", a->job.reduced, "the coarser grid the main job runs");
      sub.add_flag("--json", a->job.json, "print frontier.json on stdout");
      sub.add_flag("!--no-plots", a->job.plots, "skip the pictures (scripts/plot-frontier, gnuplot)");
      a->meters.add(sub);
      sub.add_option("--min-time", a->job.min_time, "seconds of timed decode repetitions per point")
          ->check(non_negative())
          ->capture_default_str();
      sub.add_option("--max-time", a->job.max_time,
                     "at most these seconds of timed decode (and of warm-up) repetitions per point, once --min-reps "
                     "are done; corpus runs lower it")
          ->check(non_negative())
          ->capture_default_str();
      sub.add_option("--min-reps", a->job.min_reps, "minimum timed decode repetitions per point")
          ->check(positive())
          ->capture_default_str();
      sub.add_option("--encode-reps", a->job.encode_reps,
                     "timed encodes per point, their median the encode time (more than 1: one untimed warm-up first)")
          ->check(positive())
          ->capture_default_str();
      sub.add_option("--sample-poses", a->job.sample_poses,
                     "random poses a sampling repetition decodes (0: sampling not measured); corpus runs lower it")
          ->check(non_negative())
          ->capture_default_str();
      a->profiles.add(sub);
      add_time_limit_option(sub, a->job.time_limit);
      add_progress_option(sub, a->job.progress);
      sub.callback([a, &sub] { run(*a, options_of(sub)); });
    },
    55);

}  // namespace
}  // namespace bap::cli
