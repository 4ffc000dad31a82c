#pragma once
// Runs the built bapbench with a shell command line, for the CLI tests.
#include <string>

#include "shell_command.h"

namespace bap::test {

using CliResult = ShellResult;  // out: stdout, and stderr too unless it was discarded

enum class Stderr { merged, discarded };

inline CliResult run_bapbench(const std::string& args, Stderr err = Stderr::merged) {
  std::string cmd = BAPBENCH_BINARY_DIR;  // += not +: GCC 12 -Warray-bounds misfires on literal + string at -O1
  cmd += "/bench/bapbench ";
  cmd += args;
  cmd += err == Stderr::merged ? " 2>&1" : " 2>/dev/null";
  return run_command(cmd);
}

}  // namespace bap::test
