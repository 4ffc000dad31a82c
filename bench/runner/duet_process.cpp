#include "bench/runner/duet_process.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace bap::bench {

WorkerProcess::WorkerProcess(std::string name, std::vector<std::string> argv) : name_(std::move(name)), argv_(std::move(argv)) {
  ::signal(SIGPIPE, SIG_IGN);  // a worker that died must not take the coordinator with it: write() says EPIPE
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0)
    throw WorkerFailure(fmt::format("worker {}: pipe: {}", name_, std::strerror(errno)), false);
  char tmpl[] = "/tmp/bapbench-duet-stderr.XXXXXX";
  const int err = ::mkstemp(tmpl);
  if (err < 0) throw WorkerFailure(fmt::format("worker {}: mkstemp: {}", name_, std::strerror(errno)), false);
  err_path_ = tmpl;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in[0], 0);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  posix_spawn_file_actions_adddup2(&fa, err, 2);
  std::vector<char*> args;
  for (auto& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);
  const int rc = ::posix_spawnp(&pid_, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(in[0]);
  ::close(out[1]);
  ::close(err);
  to_ = in[1];
  from_ = out[0];
  if (rc != 0) {
    pid_ = -1;
    throw WorkerFailure(fmt::format("worker {}: cannot start {}: {}", name_, argv_.front(), std::strerror(rc)), false);
  }
}

WorkerProcess::~WorkerProcess() {
  if (to_ >= 0) ::close(to_);
  if (from_ >= 0) ::close(from_);
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  if (!err_path_.empty()) {
    std::error_code ec;
    std::filesystem::remove(err_path_, ec);
  }
}

std::string WorkerProcess::command() const {
  std::string s;
  for (const auto& a : argv_) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string WorkerProcess::stderr_tail() const {
  std::ifstream f(err_path_);
  std::string line, last;
  while (std::getline(f, line))
    if (!line.empty()) last = line;
  return last;
}

void WorkerProcess::fail(const std::string& what) {
  // Give a dying worker a moment to be reaped, so its status can be named.
  std::string status;
  bool usage = false;
  if (pid_ > 0) {
    int st = 0;
    pid_t r = 0;
    for (int k = 0; k < 50 && (r = ::waitpid(pid_, &st, WNOHANG)) == 0; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (r == pid_) {
      pid_ = -1;
      if (WIFEXITED(st)) {
        status = fmt::format(", exit status {}", WEXITSTATUS(st));
        usage = !ready_ && WEXITSTATUS(st) == 2;
      } else if (WIFSIGNALED(st)) {
        status = fmt::format(", killed by signal {}", WTERMSIG(st));
      }
    }
  }
  const std::string tail = stderr_tail();
  throw WorkerFailure(fmt::format("duet: worker {} ({}) {}{}{}", name_, command(), what, status,
                                  tail.empty() ? "" : "; its last message: " + tail),
                      usage);
}

void WorkerProcess::send(const std::string& line) {
  const std::string s = line + "\n";
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(to_, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("stopped reading requests (" + std::string(std::strerror(errno)) + ")");
    done += static_cast<std::size_t>(n);
  }
}

std::string WorkerProcess::receive(double timeout_s, const std::string& doing) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    if (auto nl = buffer_.find('\n'); nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      if (line.rfind("error ", 0) == 0) fail(fmt::format("failed while {}: {}", doing, line.substr(6)));
      return line;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      ::kill(pid_, SIGKILL);
      fail(fmt::format("gave no answer within {} s while {} (killed)", timeout_s, doing));
    }
    pollfd p{from_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) fail(fmt::format("poll: {}", std::strerror(errno)));
    if (r == 0) continue;
    char buf[4096];
    const ssize_t n = ::read(from_, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(fmt::format("exited while {}", doing));
    buffer_.append(buf, static_cast<std::size_t>(n));
  }
}

void WorkerProcess::stop(double timeout_s) {
  if (pid_ <= 0) return;
  // A worker that already failed is killed by the destructor; here the orderly end.
  send("quit");
  try {
    (void)receive(timeout_s, "stopping");
  } catch (const WorkerFailure&) {
  }
  ::close(to_);
  to_ = -1;
  int st = 0;
  for (int k = 0; k < static_cast<int>(timeout_s * 100); ++k) {
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      pid_ = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace bap::bench
