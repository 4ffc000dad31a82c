#pragma once
// What the bapbench binary was built from.
#include <string>

#include "reports/machine_report.h"

namespace bap::cli {

// The git commit stamped at build time ("<sha>", "<sha>-dirty" or "unknown"); cmake/stamp_commit.cmake.
const std::string& build_commit();
// Version, compiler, flags, source tree and commit, for machine.json (the caller adds OpenMP threads).
report::BuildInfo build_info();

}  // namespace bap::cli
