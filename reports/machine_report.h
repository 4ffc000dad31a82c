#pragma once
// machine.json: where a run was made (CPU, caches, TSC, kernel, compiler, commit, date) and which meters
// were used or unavailable, and why.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/run_manifest.h"

namespace bap::report {

struct BuildInfo {
  std::string version, compiler, cxx_flags, source_dir;
  std::string commit = {};  // stamped at build time; empty: ask git in source_dir
  int openmp_threads = 0;  // omp_get_max_threads() of the caller; 0 when not an OpenMP build
  // The libraries the codecs wrap, from their registry entries: {"zstd", "1.5.4 (runtime), ..."}.
  std::vector<std::pair<std::string, std::string>> codec_libraries = {};
};

// Every option of the run, by name ("min-time" -> 0.05): filled by the command from its parsed options,
// so a new option is recorded without touching machine_report.
using RunOptions = std::map<std::string, nlohmann::json>;

// `git rev-parse HEAD` of the source tree (with "-dirty" when it has uncommitted changes), or "unknown".
std::string git_commit(const std::string& source_dir);
std::string utc_now_iso8601();

// A manifest holding the machine facts (CPU, frequency, SMT, load), the TSC rate (or why there is none),
// the build (compiler, flags, library versions, OpenMP threads), commit, date and options. The caller
// fills the rest (meters, models, data, folders) and writes it with write_manifest.
RunManifest machine_manifest(const BuildInfo& build, const RunOptions& options = {});

// Library versions: runtime where the library reports one, else the header the build was compiled against.
// `codec_libraries` (BuildInfo's) are added as they are.
nlohmann::json library_versions(const std::vector<std::pair<std::string, std::string>>& codec_libraries = {});

// An energy-model parameter file as machine.json records it: path, xxh64 of its bytes, and its values.
nlohmann::json profile_record(const std::filesystem::path& file);


}  // namespace bap::report
