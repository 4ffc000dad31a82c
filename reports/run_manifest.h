#pragma once
// machine.json, the run manifest: where a results folder was made (CPU, TSC, build, commit, date), how
// (options, meters, models, data) and what it holds (folders). Written by `tables`, `frontier` and
// `merge`; read by `compare`, `merge` and the overwrite checks, all through read_manifest: one size
// limit, one error type (InputError naming the file and the field), one message style.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bap::report {

// 1: the first versioned manifest. Files without the field are read as version 0 (older bapbench).
inline constexpr int kManifestSchemaVersion = 1;
inline constexpr std::size_t kManifestMaxBytes = std::size_t{64} << 20;

struct ManifestCorpus {
  std::string fingerprint;
  std::size_t clips = 0;
  std::string source;  // the folder or list the corpus was read from
};
struct ManifestShard {
  int k = 1, n = 1;
  std::size_t clips = 0;
  std::optional<std::string> assignment;  // how clips are dealt to shards; a merged run has none
  std::optional<std::size_t> merged_from;  // a merged run: how many shards it joined
};
// One clip measured: its name and corpus index, typed; the rest (file, hashes, rate, unit) as recorded.
struct ManifestClip {
  std::string clip;
  std::optional<std::size_t> index;
  nlohmann::json record = nlohmann::json::object();  // the whole entry, clip and index included
};
struct ManifestSkipped {
  std::string path, error;
};
struct ManifestTimeLimit {
  double seconds = 0;
  bool cut_short = false;
  std::vector<std::string> skipped;  // the units it skipped
};
// A merged run: one part (shard) it joined.
struct ManifestPart {
  int k = 1, n = 1;
  std::string dir, cpu, date, command;
  double elapsed_s = 0;
  std::size_t clips = 0;
};
struct ManifestMerge {
  std::string date, command;
  std::size_t shards = 0;
};

struct RunManifest {
  int schema_version = kManifestSchemaVersion;
  std::string git_commit, date, command;
  std::vector<std::string> folders;  // result subfolders (fps33, native); empty for a frontier run
  std::optional<double> tsc_hz;      // the TSC rate, when it was measured
  std::string tsc_unavailable;       // why there is no tsc_hz ("unavailable: ..."), when the writer said
  std::optional<ManifestCorpus> corpus;  // runs made with corpus indices (`--shard`-ready)
  std::optional<ManifestShard> shard;
  std::vector<ManifestClip> data;
  std::vector<ManifestSkipped> skipped;
  std::optional<bool> keep_going;
  std::optional<ManifestTimeLimit> time_limit;
  std::optional<double> elapsed_s;
  std::vector<ManifestPart> parts;  // a merged run's shards ("shards")
  std::optional<ManifestMerge> merged;
  // Sections each writer owns and readers show as recorded: machine facts, TSC source, build, the
  // command's options, meters, energy models, the machine's state.
  nlohmann::json machine, tsc, build, meters, models, machine_state;
  nlohmann::json options = nlohmann::json::object();
  // Keys this bapbench does not know (a newer or older writer's), carried through a merge unchanged.
  nlohmann::json extra = nlohmann::json::object();

  bool cut_short() const { return time_limit && time_limit->cut_short; }
  // machine.cpu's model name, or "unknown CPU".
  std::string cpu_name() const;
  // The name with the ARM MIDR code where there is one: "ARM Neoverse N1 (0x41/0xd0c r3p1 x80)".
  std::string cpu_label() const;
  // The CPU type runs are grouped and compared by: vendor, family, model, stepping and name (or the
  // ARM MIDR fields where the machine record has them).
  std::string cpu_key() const;
  // Each data entry's clip name, in order.
  std::vector<std::string> clips() const;

  // Checks the shape and fills the typed fields; InputError(file, "<field> ...") when it is wrong.
  static RunManifest from_json(nlohmann::json j, const std::string& file);
  // The document machine.json holds: every field above under its key.
  nlohmann::json to_json() const;
};

// <dir>/machine.json. InputError naming the file when it is missing (`what` names the command that
// makes such a folder), unreadable, too large, not JSON, of the wrong shape or of a newer schema.
RunManifest read_manifest(const std::filesystem::path& dir, const std::string& what = "`bapbench tables`");
// The one writer of machine.json (tables, frontier and merge): <dir>/machine.json, atomically. It marks
// the folder complete, so it is written last.
void write_manifest(const std::filesystem::path& dir, const RunManifest& m);

// The commit a results folder was made from, "unreadable" when its manifest is bad, empty when none.
std::string results_commit(const std::filesystem::path& dir);

}  // namespace bap::report
