// bapbench worker: the hidden side of `bapbench duet` (bench/runner/duet_worker.h), a persistent process that
// prepares its clips once and times batches of one cell on request over stdin/stdout.
#include <iostream>

#include "bench/cli/build_info.h"
#include "bench/cli/command.h"
#include "bench/cli/run_args.h"
#include "bench/runner/duet_worker.h"
#include "bench/runner/run_record.h"
#include "bench/runner/study.h"

namespace bap::cli {
namespace {

struct WorkerArgs {
  CorpusArgs corpus;
  bench::DuetWorkerOptions o;
  std::string codecs, cells = "decode,sample,encode,search";
};

const Registration reg(
    "worker", "a duet worker (bapbench duet starts it; it speaks a line protocol on stdin/stdout)",
    [](CLI::App& sub) {
      sub.group("");  // not listed in --help: people run `duet`, which starts it
      auto a = std::make_shared<WorkerArgs>();
      a->corpus.add(sub);
      sub.add_option("--fps", a->o.fps, "the reduced rate; 0 skips it")->check(non_negative());
      sub.add_flag("!--no-native", a->o.native, "skip the native rate");
      sub.add_option("--codecs", a->codecs, "as tables --codecs")->type_name("LIST");
      sub.add_option("--decoder", a->o.decoder, "BAP-Indexing decoder loop (as tables --decoder)");
      sub.add_flag("--decoder-paths", a->o.decoder_paths, "also every decoder loop this CPU runs, each its own cell");
      sub.add_option("--cells", a->cells, "kinds of cells: decode, sample, encode, search")->type_name("LIST");
      sub.add_option("--pin-cpu", a->o.pin_cpu, "CPU to run on once prepared (-2: not pinned)");
      sub.add_option("--sample-poses", a->o.sample_poses, "poses per sampling call")->check(positive());
      sub.callback([a] {
        bench::DuetWorkerOptions o = a->o;
        o.clips = a->corpus.select().clips;
        bench::StudyCodecs chosen = bench::select_study_codecs(a->codecs, "the duet");
        o.codecs = std::move(chosen.codecs);
        o.fixed_rows = std::move(chosen.fixed_rows);
        o.kinds.clear();
        for (const auto& k : bench::split_list(a->cells)) o.kinds.insert(k);
        // Preparation prints nothing: stdout is the protocol, stderr is quoted when something fails.
        bench::DuetWorker w(o);
        set_exit_code(bench::serve_duet_worker(w, build_commit(), std::cin, std::cout));
      });
    },
    900);

}  // namespace
}  // namespace bap::cli
