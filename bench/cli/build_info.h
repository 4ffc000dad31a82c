#pragma once
// What the bapbench binary was built from.
#include <string>

namespace bap::cli {

// The git commit stamped at build time ("<sha>", "<sha>-dirty" or "unknown"); cmake/stamp_commit.cmake.
const std::string& build_commit();

}  // namespace bap::cli
