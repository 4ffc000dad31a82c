#pragma once
// Runs the built bapbench with a shell command line, for the CLI tests.
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace bap::test {

struct CliResult {
  int code = -1;
  std::string out;  // stdout, and stderr too unless it was discarded
};

enum class Stderr { merged, discarded };

inline CliResult run_bapbench(const std::string& args, Stderr err = Stderr::merged) {
  std::string cmd = BAPBENCH_BINARY_DIR;  // += not +: GCC 12 -Warray-bounds misfires on literal + string at -O1
  cmd += "/bench/bapbench ";
  cmd += args;
  cmd += err == Stderr::merged ? " 2>&1" : " 2>/dev/null";
  CliResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace bap::test
