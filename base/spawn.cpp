#include "base/spawn.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

extern char** environ;

namespace bap {
namespace {

// Adds the file actions that route one of the child's streams (fd 1 or 2).
void route(posix_spawn_file_actions_t& fa, int fd, SpawnOptions::Stream s, const std::optional<std::filesystem::path>& file,
           int pipe_write) {
  if (file) {
    // No O_CLOEXEC: glibc may open the file straight onto fd, and the flag would then close it at exec.
    posix_spawn_file_actions_addopen(&fa, fd, file->c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    return;
  }
  switch (s) {
    case SpawnOptions::Stream::inherit: break;
    case SpawnOptions::Stream::capture: posix_spawn_file_actions_adddup2(&fa, pipe_write, fd); break;
    case SpawnOptions::Stream::to_stderr: posix_spawn_file_actions_adddup2(&fa, 2, fd); break;
    case SpawnOptions::Stream::null: posix_spawn_file_actions_addopen(&fa, fd, "/dev/null", O_WRONLY, 0); break;
  }
}

}  // namespace

SpawnResult spawn(const std::vector<std::string>& argv, const SpawnOptions& options) {
  SpawnResult r;
  if (argv.empty()) {
    r.error = "no program given";
    return r;
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  const bool capture = options.out == SpawnOptions::Stream::capture && !options.out_file;
  int fds[2] = {-1, -1};
  if (capture && ::pipe2(fds, O_CLOEXEC) != 0) {
    r.error = std::string("pipe: ") + std::strerror(errno);
    return r;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  route(fa, 1, options.out, options.out_file, fds[1]);
  // stderr to stdout's destination is not needed; capture on stderr means "like stdout".
  route(fa, 2, options.err == SpawnOptions::Stream::capture ? SpawnOptions::Stream::inherit : options.err,
        options.err_file, fds[1]);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (capture) ::close(fds[1]);
  if (rc != 0) {
    if (capture) ::close(fds[0]);
    r.error = "cannot run '" + argv[0] + "': " + std::strerror(rc);
    return r;
  }
  if (capture) {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n > 0) r.output.append(buf, static_cast<std::size_t>(n));
      else if (n == 0 || errno != EINTR) break;
    }
    ::close(fds[0]);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status), r.signaled = true;
  return r;
}

std::string capture_output(const std::vector<std::string>& argv) {
  SpawnOptions o;
  o.out = SpawnOptions::Stream::capture;
  o.err = SpawnOptions::Stream::null;
  SpawnResult r = spawn(argv, o);
  if (!r.ok()) return {};
  while (!r.output.empty() && (r.output.back() == '\n' || r.output.back() == '\r')) r.output.pop_back();
  return r.output;
}

}  // namespace bap
