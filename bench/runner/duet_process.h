#pragma once
// A duet worker as a child process on two pipes (its stdin and stdout), its stderr kept in a temporary file
// so that a worker's own error message can be quoted in the one line the duet ends with.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace bap::bench {

// The worker died, hung, or answered outside the protocol. `usage` when it exited 2 (its options were
// refused) before it was ready.
struct WorkerFailure : std::runtime_error {
  WorkerFailure(const std::string& what, bool usage_error) : std::runtime_error(what), usage(usage_error) {}
  bool usage;
};

class WorkerProcess {
 public:
  // posix_spawnp(argv[0], argv): never a shell. Throws WorkerFailure when it cannot be started.
  WorkerProcess(std::string name, std::vector<std::string> argv);
  ~WorkerProcess();  // kills a worker still running (SIGKILL) and reaps it
  WorkerProcess(const WorkerProcess&) = delete;
  WorkerProcess& operator=(const WorkerProcess&) = delete;

  void send(const std::string& line);
  // The next line, waiting at most timeout_s. Throws WorkerFailure naming the worker and `doing` when the
  // worker closed its output (died: with its exit status and the last line of its stderr) or timed out.
  // A line "error <text>" from the worker is a failure too.
  std::string receive(double timeout_s, const std::string& doing);
  // Sends quit and waits up to timeout_s for it to exit 0, else kills it.
  void stop(double timeout_s = 5);

  const std::string& name() const { return name_; }
  std::string command() const;  // the argv, space-joined, for messages

 private:
  [[noreturn]] void fail(const std::string& what);
  std::string stderr_tail() const;
  std::string name_;
  std::vector<std::string> argv_;
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  std::filesystem::path err_path_;
  std::string buffer_;
  bool ready_ = false;
  int status_ = -1;  // after reaping
 public:
  void set_ready() { ready_ = true; }
};

}  // namespace bap::bench
