#pragma once
// machine.json: where a run was made (CPU, caches, TSC, kernel, compiler, commit, date) and which meters
// were used or unavailable, and why.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bap::report {

struct BuildInfo {
  std::string version, compiler, cxx_flags, source_dir;
  std::string commit = {};  // stamped at build time; empty: ask git in source_dir
};

// `git rev-parse HEAD` of the source tree (with "-dirty" when it has uncommitted changes), or "unknown".
std::string git_commit(const std::string& source_dir);
std::string utc_now_iso8601();

// Machine facts + build; the caller adds "meters", "models", "data" and "options".
nlohmann::json machine_json(const BuildInfo& build);

// The commit a results folder was made from (its machine.json), or empty when there is none.
std::string results_commit(const std::filesystem::path& dir);

}  // namespace bap::report
