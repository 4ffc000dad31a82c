#pragma once
// The three error kinds every part throws, and the exit codes the CLI maps them to.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace bap {

// Documented in `bapbench --help` and README.md.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,     // a check failed (e.g. a profile regression), nothing wrong with the input
  kExitUsage = 2,       // bad command line
  kExitBadInput = 3,    // a file that cannot be parsed or decoded
  kExitIo = 4,          // the file system refused (open, write, rename)
  kExitTimeLimit = 5,   // --time-limit passed: what was done is written, the rest was skipped (listed)
};

// Bad input: names the file, the position (a line or a byte offset) and the reason.
class InputError : public std::runtime_error {
 public:
  enum class Where { none, line, byte };

  static InputError at_line(std::string file, std::uint64_t line, std::string reason) {
    return InputError(std::move(file), Where::line, line, std::move(reason));
  }
  static InputError at_byte(std::string file, std::uint64_t offset, std::string reason) {
    return InputError(std::move(file), Where::byte, offset, std::move(reason));
  }
  static InputError whole_file(std::string file, std::string reason) {
    return InputError(std::move(file), Where::none, 0, std::move(reason));
  }

  const std::string& file() const { return file_; }
  Where where() const { return where_; }
  std::uint64_t position() const { return position_; }
  const std::string& reason() const { return reason_; }

 private:
  InputError(std::string file, Where where, std::uint64_t pos, std::string reason)
      : std::runtime_error(format(file, where, pos, reason)),
        file_(std::move(file)), where_(where), position_(pos), reason_(std::move(reason)) {}
  static std::string format(const std::string& file, Where where, std::uint64_t pos, const std::string& reason) {
    switch (where) {
      case Where::line: return file + ":" + std::to_string(pos) + ": " + reason;
      case Where::byte: return file + ":byte " + std::to_string(pos) + ": " + reason;
      case Where::none: break;
    }
    return file + ": " + reason;
  }
  std::string file_;
  Where where_;
  std::uint64_t position_;
  std::string reason_;
};

// Bad arguments or options (an impossible QCP, an unknown codec).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The operating system refused: open, read, write, rename.
class IoError : public std::runtime_error {
 public:
  IoError(const std::string& path, const std::string& reason) : std::runtime_error(path + ": " + reason) {}
};

}  // namespace bap
