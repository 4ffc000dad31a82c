#pragma once
// Runs a program with an argv, never through a shell: paths with spaces or quotes reach it as typed.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bap {

struct SpawnOptions {
  enum class Stream { inherit, capture, to_stderr, null };
  Stream out = Stream::inherit;  // the child's stdout
  Stream err = Stream::inherit;  // the child's stderr (capture is not offered: one pipe is read)
  std::optional<std::filesystem::path> err_file;  // stderr into this file instead (truncated)
  std::optional<std::filesystem::path> out_file;  // stdout into this file instead (truncated)
};

struct SpawnResult {
  int exit_code = -1;     // the exit status; 128 + signal when killed; -1 when it never ran
  bool signaled = false;
  std::string output;     // stdout, when captured
  std::string error;      // why it could not be started (empty when it ran)
  bool ok() const { return error.empty() && exit_code == 0; }
};

// posix_spawnp(argv[0] on PATH, argv), then waitpid. Never throws for a program that is missing
// or fails: the result says so.
SpawnResult spawn(const std::vector<std::string>& argv, const SpawnOptions& options = {});

// stdout of a successful run, trailing newlines trimmed; empty when it failed (stderr is discarded).
std::string capture_output(const std::vector<std::string>& argv);

}  // namespace bap
