#pragma once
// Runs a shell command line and keeps its stdout and exit status: the one popen of the tests that drive
// bapbench, scripts and cluster engines as a user would.
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace bap::test {

struct ShellResult {
  int code = -1;    // the exit status, or 128 + the signal that ended it
  std::string out;  // stdout (and whatever the command line redirects into it)
};

inline ShellResult run_command(const std::string& cmd) {
  ShellResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
  return r;
}

}  // namespace bap::test
