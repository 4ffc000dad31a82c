#pragma once
// Runs a shell command line and keeps its stdout and exit status: the one popen of the tests that drive
// bapbench, scripts and cluster engines as a user would.
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <iterator>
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

// POSIX shell single quotes: how a test hands a path to `sh -c` (bapbench itself uses no shell).
inline std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

struct SplitResult {
  int code = -1;
  std::string out, err;
};

// Runs `cmd` with stdout and stderr kept apart (stderr through `err_file`).
inline SplitResult run_split(const std::string& cmd, const std::string& err_file) {
  const ShellResult s = run_command(cmd + " 2>" + shell_quote(err_file));
  SplitResult r{s.code, s.out, {}};
  std::ifstream in(err_file);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

}  // namespace bap::test
