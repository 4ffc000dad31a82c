#pragma once
// bapbench merge: the shard folders of `tables --shard K/N` back into one run, with distributions
// across motions. Shards of one CPU type give one run; several CPU types give one run each plus a
// comparison by the rules of `compare`.
#include <filesystem>
#include <string>
#include <vector>

namespace bap::report {

struct MergeOptions {
  bool plots = true;         // distribution pictures (gnuplot)
  bool force = false;        // write into a folder that holds another commit's results
  std::string command;       // the command line, for machine.json and summary.md
};

struct MergeResult {
  std::vector<std::filesystem::path> runs;  // the merged run folders: OUT, or OUT/<cpu> per CPU type
  std::size_t shards = 0, clips = 0;
  std::vector<std::string> pictures;        // relative to OUT
  bool compared = false;                    // OUT/compare.csv written
};

// Checks that the shards share commit, options, corpus and frame-rate folders (UsageError naming the
// difference), that each CPU type holds every shard 1..N exactly once (UsageError naming the missing
// or doubled ones), and reads each shard's machine.json and CSVs (InputError when malformed, or when a
// folder has no machine.json: an unfinished shard). Writes, per CPU type, the tables of one run (rows in
// corpus order), distribution.csv, distribution_values.csv, pictures, summary.md and machine.json (last).
MergeResult merge_shards(const std::filesystem::path& out, const std::vector<std::filesystem::path>& shards,
                         const MergeOptions& opt = {});

}  // namespace bap::report
