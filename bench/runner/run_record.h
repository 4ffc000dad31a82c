#pragma once
// What `tables` and `frontier` record of a run in machine.json, the same way, so `bapbench merge` can
// check that shards belong together: every option, the clips (corpus, shard, data hashes, skipped
// files), the meters and the CPU energy model.
#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <vector>

#include "bench/runner/corpus.h"
#include "bench/runner/runner.h"
#include "energy/cpu_model.h"
#include "reports/machine_report.h"
#include "reports/run_manifest.h"

namespace bap::bench {

// "a,b,,c" -> {"a", "b", "c"}
std::vector<std::string> split_list(const std::string& s);


// The clips of `--data`, `--clips` and `--shard`, with the files discovery skipped (--keep-going)
// reported on stderr, one `bapbench: <file>: <reason> (skipped: --keep-going)` line each.
ClipSelection select_run_clips(const std::filesystem::path& data, const std::string& clips,
                                      const std::string& shard, bool keep_going,
                                      const std::optional<LengthUnit>& length_unit = std::nullopt);
// `tables --json`'s "tables": each rate folder's Table 1–3 rows, read back from the CSVs it wrote
// ({"fps33": {"table1": [{"motion": "jog", "raw_bytes": 11904, ...}], ...}}): numbers as numbers,
// true/false as booleans, empty cells as null.
nlohmann::json table_rows_json(const std::filesystem::path& out, const std::vector<std::string>& folders);

// The line a skipped file gets on stderr.
void print_skipped(const std::string& error);

// Fills the manifest's data (each measured clip's path, corpus index and xxh64 of its files; not those in
// `failed`), corpus, shard, skipped and keep_going, which a merge checks and joins.
void record_selection(report::RunManifest& m, const ClipSelection& sel, const std::set<std::string>& failed,
                      const std::vector<SkippedFile>& skipped, bool keep_going);

// machine.json's "meters", and the same as lines for summary.md and the console.
struct MeterRecord {
  nlohmann::json json;
  std::vector<std::string> lines;
};
MeterRecord meter_record(const Runner& runner, bool counters_requested);

// machine.json's models.cpu: the chosen profile's file, values and rule, or why there is none.
nlohmann::json cpu_model_record(const CpuProfileChoice& choice);

}  // namespace bap::bench
