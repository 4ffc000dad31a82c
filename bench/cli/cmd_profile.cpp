// bapbench profile: deterministic decode cost (callgrind instruction counts) against a committed
// baseline, with a regression gate (bench/runner/profile_job.h runs it).
#include <memory>

#include "bench/cli/build_info.h"
#include "bench/cli/command.h"
#include "bench/runner/profile_job.h"

namespace bap::cli {
namespace {

const Registration reg(
    "profile", "deterministic decode instruction counts under callgrind, gated against a committed baseline",
    [](CLI::App& sub) {
      auto a = std::make_shared<bench::ProfileJob>();
      sub.add_option("--driver", a->driver, "bapbench_profile to run (default: beside bapbench)")->type_name("FILE");
      sub.add_option("--valgrind", a->valgrind, "valgrind executable")->type_name("PROGRAM")->capture_default_str();
      sub.add_option("--reps", a->reps, "decodes per codec × clip")->capture_default_str();
      sub.add_option("--runs", a->runs, "callgrind runs; counts must be identical across them")->capture_default_str();
      sub.add_option("--clips", a->clips, "clips (default: 02_03,02_01,16_01,16_05,05_02)")->type_name("LIST");
      sub.add_option("--codecs", a->codecs, "codecs (default: all registered)")->type_name("LIST");
      sub.add_flag("--cache-sim", a->cache_sim, "also estimate L1/LL misses (--cache-sim=yes)");
      sub.add_option("--baseline", a->baseline, "baseline CSV (default: bench/baseline/decode-profile.csv)")->type_name("FILE");
      sub.add_option("--tolerance", a->tolerance_pct, "allowed increase in instructions/frame, %")->capture_default_str();
      sub.add_flag("--update-baseline", a->update_baseline, "rewrite the baseline from this run");
      sub.add_flag("!--no-perf", a->perf, "skip the native run that reads real perf counters");
      sub.add_option("-o,--out,--output", a->out, "profile CSV")->type_name("FILE")->capture_default_str();
      sub.add_option("--work", a->work, "folder for the callgrind dumps (default: a temp folder, removed)")->type_name("DIR");
      sub.callback([a] {
        bench::ProfileJob job = *a;
        const report::BuildInfo build = build_info();
        job.compiler = build.compiler;
        job.cxx_flags = build.cxx_flags;
        set_exit_code(bench::run_profile_job(job));
      });
    },
    70);

}  // namespace
}  // namespace bap::cli
