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
};
struct ManifestShard {
  int k = 1, n = 1;
  std::size_t clips = 0;
};

struct RunManifest {
  int schema_version = kManifestSchemaVersion;
  std::string git_commit;
  std::vector<std::string> folders;  // result subfolders (fps33, native); empty for a frontier run
  std::optional<double> tsc_hz;      // the TSC rate, when it was measured
  std::optional<ManifestCorpus> corpus;  // runs made with corpus indices (`--shard`-ready)
  std::optional<ManifestShard> shard;
  bool cut_short = false;  // --time-limit stopped it
  // The whole document: every field above, plus the pass-through sections (machine, build, options,
  // meters, models, data, skipped, command, date, elapsed_s, ...), as written.
  nlohmann::json doc = nlohmann::json::object();

  // machine.cpu's model name, or "unknown CPU".
  std::string cpu_name() const;
  // The name with the ARM MIDR code where there is one: "ARM Neoverse N1 (0x41/0xd0c r3p1 x80)".
  std::string cpu_label() const;
  // The CPU type runs are grouped and compared by: vendor, family, model, stepping and name (or the
  // ARM MIDR fields where the machine record has them).
  std::string cpu_key() const;
  // Each data entry's clip name, in order.
  std::vector<std::string> clips() const;
  const nlohmann::json& options() const;

  // Checks the shape and fills the typed fields; InputError(file, "<field> ...") when it is wrong.
  static RunManifest from_json(nlohmann::json j, const std::string& file);
  // The document with schema_version and the typed fields written over the pass-through ones.
  nlohmann::json to_json() const;
};

// <dir>/machine.json. InputError naming the file when it is missing (`what` names the command that
// makes such a folder), unreadable, too large, not JSON, of the wrong shape or of a newer schema.
RunManifest read_manifest(const std::filesystem::path& dir, const std::string& what = "`bapbench tables`");
// Writes <dir>/machine.json atomically; it marks the folder complete, so it is written last.
void write_manifest(const std::filesystem::path& dir, const RunManifest& m);

// The commit a results folder was made from, "unreadable" when its manifest is bad, empty when none.
std::string results_commit(const std::filesystem::path& dir);

}  // namespace bap::report
