#include "energy/run_counted.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <memory>

#include "base/error.h"
#include "energy/clock.h"
#include "energy/impl/sysfs.h"

namespace bap {

CountedRun run_counted(const std::vector<std::string>& argv, const std::vector<std::string>& events,
                       CounterOptions options) {
  if (argv.empty()) throw UsageError("measure: no command given (use: bapbench measure --events ... -- CMD ARGS)");
  int go[2], exec_status[2];
  if (::pipe2(go, O_CLOEXEC) != 0) throw IoError("pipe", energy_impl::errno_text(errno));
  if (::pipe2(exec_status, O_CLOEXEC) != 0) {
    ::close(go[0]), ::close(go[1]);
    throw IoError("pipe", energy_impl::errno_text(errno));
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  pid_t child = ::fork();
  if (child < 0) throw IoError("fork", energy_impl::errno_text(errno));
  if (child == 0) {
    ::close(go[1]);
    ::close(exec_status[0]);
    char c;
    while (::read(go[0], &c, 1) < 0 && errno == EINTR) {
    }
    ::execvp(args[0], args.data());
    int err = errno;
    [[maybe_unused]] auto n = ::write(exec_status[1], &err, sizeof err);
    ::_exit(127);
  }
  ::close(go[0]);
  ::close(exec_status[1]);

  options.pid = child;
  options.inherit = true;
  options.enable_on_exec = true;
  auto group = std::make_unique<CounterGroup>(events, options);
  CountedRun run;
  bool inherit_refused = false;
  for (const auto& e : group->events())
    if (!e.opened && e.drop == CounterDrop::not_supported && e.reason.find("EINVAL") != std::string::npos)
      inherit_refused = true;
  if (inherit_refused) {
    // Some kernels refuse inherit with PERF_FORMAT_GROUP: count the command itself, not its children.
    options.inherit = false;
    auto retry = std::make_unique<CounterGroup>(events, options);
    if (retry->opened_count() > group->opened_count()) {
      group = std::move(retry);
      run.notes.push_back("counting the command only, not its children (the kernel refused inherit for grouped reads)");
    }
  }
  std::uint64_t t0 = steady_now_ns();
  [[maybe_unused]] auto w = ::write(go[1], "g", 1);
  ::close(go[1]);
  int err = 0;
  ssize_t n;
  while ((n = ::read(exec_status[0], &err, sizeof err)) < 0 && errno == EINTR) {
  }
  ::close(exec_status[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  run.wall_s = static_cast<double>(steady_now_ns() - t0) / 1e9;
  if (n == static_cast<ssize_t>(sizeof err))
    throw UsageError(fmt::format("measure: cannot run '{}': {}", argv[0], energy_impl::errno_text(err)));
  group->stop();
  run.events = group->events();
  run.counts = group->read();
  if (WIFEXITED(status)) run.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) run.exit_code = 128 + WTERMSIG(status), run.signaled = true;
  return run;
}

}  // namespace bap
