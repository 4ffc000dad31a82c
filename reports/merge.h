#pragma once
// bapbench merge: the shard folders of `tables --shard K/N` back into one run, with distributions
// across motions, or those of `frontier --shard K/N` into one frontier. Shards of one CPU type give one
// run; several CPU types give one run each, plus (tables) a comparison by the rules of `compare`.
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/csv.h"
#include "reports/frontier.h"

namespace bap::report {

struct MergeOptions {
  bool plots = true;         // pictures (gnuplot): distributions, and a frontier's per-clip ones unless the
                             // shards were all run with --no-plots
  bool force = false;        // write into a folder that holds another commit's results
  std::string command;       // the command line, for machine.json and summary.md
};

struct MergeResult {
  std::vector<std::filesystem::path> runs;  // the merged run folders: OUT, or OUT/<cpu> per CPU type
  std::size_t shards = 0, clips = 0;
  std::string kind;                         // "tables" or "frontier": the command the shards came from
  std::vector<std::string> pictures;        // relative to OUT
  bool compared = false;                    // OUT/compare.csv written
};

// Per-clip CSVs of several shards as one table: every row, sorted by its clip's corpus position
// (`index`; stable, so one clip's rows keep their order). A part without rows may lack the columns
// that depend on rows (a frontier's per-bandwidth ones); otherwise the headers must agree (UsageError).
CsvTable merge_rows_by_clip(const std::vector<std::filesystem::path>& parts, const std::map<std::string, std::size_t>& index);

// merge_rows_by_clip's table streamed to `target` (atomic): one part read at a time, its rows set
// aside in an unlinked spool file beside the target and copied out in corpus order, so memory holds
// one small range per clip and part, not the rows. Returns the rows written.
std::size_t write_rows_by_clip(const std::filesystem::path& target, const std::vector<std::filesystem::path>& parts,
                               const std::map<std::string, std::size_t>& index);

// Per-clip JSON documents of several shards (energy.json, frontier.json) as one, streamed to `target`
// as nlohmann's dump(indent) writes it, plus a newline: each top-level array whose entries all name a
// "clip" holds every part's entries in corpus order (one part parsed at a time, its entries spooled as
// write_rows_by_clip's rows); any other top-level value must be the same in every part (UsageError
// naming the key), except those in `first_wins`, taken from the first part. `edit` may change those
// values (not the per-clip arrays) before the write. Returns them. InputError when a part is not a
// JSON object or names a clip outside `index`.
nlohmann::json write_json_by_clip(const std::filesystem::path& target, const std::vector<std::filesystem::path>& parts,
                                  const std::map<std::string, std::size_t>& index,
                                  const std::set<std::string>& first_wins, int indent,
                                  const std::function<void(nlohmann::json&)>& edit = {});

// frontier.csv, frontier_equal_error.csv and frontier.json of `parts` (folders that each hold the
// frontier of some clips of one corpus) as one run's, in `out`, streamed (write_rows_by_clip,
// write_json_by_clip: memory does not grow with the points): rows in corpus order; the Pareto flags
// and equal-error cells as each part computed them, since both compare the points of one clip only
// (report::mark_pareto, report::equal_error_table); frontier.json's meta is the first part's plus
// `merged`. With `plots`, the pictures (report::plot_frontier).
inline constexpr std::size_t kMergeListedClips = 20;  // summary.md lists each clip's table up to this many
struct MergedFrontier {
  std::vector<std::string> clips;     // in corpus order
  std::size_t point_count = 0, pareto_count = 0, cell_count = 0;  // pareto: on max error
  std::vector<std::pair<std::string, std::size_t>> codec_points;  // points per codec, first seen
  std::vector<double> rates;                                      // fps, first seen
  bool corpus = false;                // corpus.csv and corpus.md written
  // Read back (report::read_frontier_points) for the summary only up to kMergeListedClips clips.
  std::vector<FrontierPoint> points;
  std::vector<EqualErrorCell> table;
  std::vector<std::string> pictures;  // relative to `out`
};
MergedFrontier merge_frontier(const std::filesystem::path& out, const std::vector<std::filesystem::path>& parts,
                              const std::map<std::string, std::size_t>& index, const nlohmann::json& merged,
                              bool plots, const std::string& commit);
// The summary.md section of a merged frontier: frontier_markdown's per-clip tables up to
// kMergeListedClips clips; beyond, the counts, pointing to frontier.csv, frontier_equal_error.csv and corpus.md.
std::string merged_frontier_markdown(const MergedFrontier& fr, const std::vector<std::string>& pictures,
                                     const std::string& heading);

// Checks that the shards come from one command (tables, or frontier: a folder with frontier.csv) and
// share commit, options, corpus and frame-rate folders (UsageError naming the difference), that each
// CPU type holds every shard 1..N exactly once (UsageError naming the missing or doubled ones), and
// reads each shard's machine.json and CSVs (InputError when malformed, or when a folder has no
// machine.json: an unfinished shard). Writes, per CPU type, the tables of one run (rows in corpus
// order), distribution.csv, distribution_values.csv, and the frontier of a tables' frame-rate
// subfolder; or frontier.csv/.json and frontier_equal_error.csv; then pictures, summary.md and
// machine.json (last).
MergeResult merge_shards(const std::filesystem::path& out, const std::vector<std::filesystem::path>& shards,
                         const MergeOptions& opt = {});

}  // namespace bap::report
