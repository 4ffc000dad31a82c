// bapbench duet: the same cells under two builds or two option sets, timed in one window, batch against
// batch (bench/runner/duet.h, reports/duet.h; docs/measuring.md#duet-timing).
#include <fmt/format.h>

#include "base/error.h"
#include "bench/cli/command.h"
#include "bench/cli/run_args.h"
#include "bench/runner/duet.h"
#include "bench/runner/duet_process.h"
#include "bench/runner/progress.h"
#include "bench/runner/study.h"
#include "reports/duet.h"

namespace bap::cli {
namespace {

struct DuetArgs {
  bench::DuetOptions o;
  std::string a_args, b_args, data, clips, codecs, cells = "decode,sample,encode,search", pin = "same";
  double fps = 33, threshold_pct = 3, batch_ms = 5;
  bool native = true, decoder_paths = false;
  std::string out = "out/duet";
};

void run(DuetArgs& a) {
  bench::DuetOptions o = a.o;
  o.args_a = bench::split_args(a.a_args);
  o.args_b = bench::split_args(a.b_args);
  o.threshold = a.threshold_pct / 100;
  o.batch_seconds = a.batch_ms / 1000;
  o.rep_seconds = std::min(o.rep_seconds, o.batch_seconds);
  o.pin = bench::parse_duet_pin(a.pin);
  (void)bench::parse_progress_mode(o.progress);
  (void)bench::select_study_codecs(a.codecs, "the duet");  // before any worker starts: names and settings
  auto& w = o.worker_args;
  if (!a.data.empty()) w.insert(w.end(), {"--data", a.data});
  if (!a.clips.empty()) w.insert(w.end(), {"--clips", a.clips});
  if (!a.codecs.empty()) w.insert(w.end(), {"--codecs", a.codecs});
  w.insert(w.end(), {"--fps", report::format_number(a.fps, 6), "--cells", a.cells});
  if (!a.native) w.push_back("--no-native");
  if (a.decoder_paths) w.push_back("--decoder-paths");
  std::error_code ec;
  if (std::filesystem::exists(a.out, ec) && !std::filesystem::is_directory(a.out, ec))
    throw IoError(a.out, "exists and is not a folder (--out)");
  report::DuetInput in;
  try {
    in = bench::run_duet(o);
  } catch (const bench::WorkerFailure& e) {
    // One line, and nothing written: a duet with a failed side has no results.
    if (e.usage) throw UsageError(e.what());
    throw IoError(e.what(), "no results written");
  }
  const report::DuetOutcome r = report::duet_outcome(in);
  report::write_duet(r, a.out);
  fmt::print("{}wrote {}/duet.csv, duet.json, duet.md ({} cells, {} rounds)\n", r.comparison.text(), a.out,
             r.comparison.cells.size(), in.meta.value("rounds", 0));
}

const Registration reg(
    "duet",
    "time the same cells under two builds (or two option sets) in one window, batch against batch in random "
    "order: ratio B/A with a paired interval and a verdict per cell",
    [](CLI::App& sub) {
      auto a = std::make_shared<DuetArgs>();
      sub.add_option("A", a->o.program_a, "the bapbench binary of side A")->required()->type_name("BINARY");
      sub.add_option("B", a->o.program_b, "the bapbench binary of side B (may be A, with other --b-args)")
          ->required()->type_name("BINARY");
      sub.add_option("--a-args", a->a_args, "worker options of A only, e.g. \"--decoder scalar\"")->type_name("ARGS");
      sub.add_option("--b-args", a->b_args, "worker options of B only, e.g. \"--decoder avx2\"")->type_name("ARGS");
      sub.add_option("--data", a->data, "as tables --data")->type_name("DIR");
      sub.add_option("--clips", a->clips, "only these clips or motions (comma-separated)")->type_name("LIST");
      sub.add_option("--fps", a->fps, "the reduced rate; 0 skips it")->check(non_negative())->capture_default_str();
      sub.add_flag("!--no-native", a->native, "skip the native rate");
      sub.add_option("--codecs", a->codecs, "only these codecs or streams, as tables --codecs (bounded-pack:max-error=0.1,1: fixed-options cells)")->type_name("LIST");
      sub.add_option("--cells", a->cells, "kinds of cells: decode, sample (pose sampling), encode, search (QCP search)")
          ->type_name("LIST")->capture_default_str();
      sub.add_flag("--decoder-paths", a->decoder_paths,
                   "also time every decoder loop this CPU runs of each codec that has several (bai8@avx2, ...)");
      add_out_option(sub, a->out);
      sub.add_flag("--noise", a->o.noise,
                   "run a second worker of A in the same rounds: a cell whose A/A interval reaches beyond --threshold "
                   "gets that as its noise floor");
      sub.add_option("--threshold", a->threshold_pct, "noise floor in %: `faster`/`slower` need the whole interval beyond it")
          ->capture_default_str()->check(CLI::Range(0.0, 1000.0));
      sub.add_option("--max-time", a->o.max_time, "seconds of rounds at most (the workers' preparation not counted)")
          ->check(positive())->capture_default_str();
      sub.add_option("--rounds", a->o.max_rounds, "rounds at most")->check(CLI::Range(3, 100000))->capture_default_str();
      sub.add_option("--batch-ms", a->batch_ms, "milliseconds of repetitions per batch, about")
          ->check(positive())->capture_default_str();
      sub.add_option("--pin", a->pin,
                     "same: both workers on one CPU; swap: on two CPUs, trading them every round; none")
          ->type_name("same|swap|none")->capture_default_str();
      sub.add_option("--pin-cpu", a->o.pin_cpu, "the CPU of --pin same (-1: the one duet starts on)")->capture_default_str();
      sub.add_option("--seed", a->o.seed, "the rounds' random order (0: from the clock; in duet.json)");
      sub.add_option("--worker-timeout", a->o.batch_timeout, "seconds a worker may take to answer one request")
          ->check(positive())->capture_default_str();
      add_progress_option(sub, a->o.progress);
      sub.callback([a] { run(*a); });
    },
    65);

}  // namespace
}  // namespace bap::cli
