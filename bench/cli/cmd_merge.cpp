// bapbench merge: `tables --shard K/N` folders back into one run, with distributions across motions,
// or `frontier --shard K/N` folders into one frontier.
#include <fmt/format.h>

#include "bench/cli/command.h"
#include "base/atomic_file.h"
#include "reports/merge.h"

namespace bap::cli {
namespace {

struct MergeArgs {
  std::string out;
  std::vector<std::string> shards;
  bool plots = true, force = false;
};

const Registration reg(
    "merge", "join the shard folders of `tables --shard K/N` (or `frontier --shard K/N`) into one run, with distributions across motions",
    [](CLI::App& sub) {
      auto a = std::make_shared<MergeArgs>();
      sub.add_option("out", a->out, "folder to write (one run; one per CPU type plus compare.csv when shards ran on several)")
          ->type_name("DIR")
          ->required();
      sub.add_option("shards", a->shards, "shard folders written by `bapbench tables --shard K/N --out DIR` (or `frontier`)")
          ->type_name("DIR")
          ->required()
          ->expected(1, -1)
          ->check(existing_dir("SHARD_DIR"));
      sub.add_flag("!--no-plots", a->plots, "skip the pictures (gnuplot): distributions and a frontier's per-clip ones (those are skipped anyway when every shard ran with --no-plots)");
      sub.add_flag("--force", a->force, "write into a folder that holds another commit's results");
      sub.footer(
          "Exit codes: 2 when the shards do not belong together (command, commit, options, corpus or shard set\n"
          "differ; a shard missing or given twice); 3 when a shard folder is unfinished or malformed; 4 on I/O failure.");
      sub.callback([a] {
        check_output_folder(a->out, "OUT");  // before any shard is read
        std::vector<std::filesystem::path> dirs(a->shards.begin(), a->shards.end());
        report::MergeOptions opt;
        opt.plots = a->plots;
        opt.force = a->force;
        opt.command = command_line();
        report::MergeResult r = report::merge_shards(a->out, dirs, opt);
        for (const auto& run : r.runs) fmt::print("wrote {} ({} clips from {} shards)\n", run.string(), r.clips, r.shards);
        if (r.compared) fmt::print("wrote {}/compare.csv ({} CPU types)\n", a->out, r.runs.size());
        if (r.kind == "frontier")
          fmt::print("  frontier.csv, frontier.json, frontier_equal_error.csv, {} pictures, summary.md\n", r.pictures.size());
        else
          fmt::print("  distribution.csv, distribution_values.csv, {} pictures, summary.md\n", r.pictures.size());
      });
    },
    55);

}  // namespace
}  // namespace bap::cli
