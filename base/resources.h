#pragma once
// Where the files a binary needs at run time live (data/, scripts/, energy/profiles/, bench/baseline/).
#include <filesystem>
#include <string>

namespace bap {

// In order: $BAPBENCH_HOME; <bin>/../share/bapbench beside an installed binary (found through
// /proc/self/exe, so a moved install still works); the source tree the binary was built from.
std::filesystem::path resource_root();
// resource_root() / relative, e.g. resource_path("scripts/plot").
std::filesystem::path resource_path(const std::filesystem::path& relative);
// The running binary (/proc/self/exe), empty when unreadable.
std::filesystem::path self_exe();

}  // namespace bap
