#pragma once
// Outputs are written to a temporary file in the target folder, flushed, fsync'ed and renamed, so a
// failed or interrupted run never leaves a half-written file or clobbers an existing one.
#include <cstddef>
#include <filesystem>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace bap {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // discards the temporary file unless commit() succeeded

  std::ostream& stream() { return buffer_; }
  void write(std::span<const std::byte> bytes);
  void write(std::string_view text) { buffer_ << text; }
  // Writes the buffer to `<target>.tmp.<pid>.<n>`, fsyncs it and renames it over the target. Throws IoError.
  void commit();

  const std::filesystem::path& target() const { return target_; }

 private:
  std::filesystem::path target_;
  std::ostringstream buffer_;
  bool committed_ = false;
};

// One output file written as it goes, for outputs too large to hold: `<target>.tmp.<pid>.s<n>`
// (remove_stale_temporaries' pattern), fsync'ed and renamed over the target by commit(); the
// destructor removes the temporary unless committed. IoError.
class StreamedFile {
 public:
  explicit StreamedFile(std::filesystem::path target);
  ~StreamedFile();
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;
  void write(std::string_view text);
  void append(StreamedFile& other);  // another streamed file's bytes so far (read back from its temporary)
  void commit();
  const std::filesystem::path& target() const { return target_; }

 private:
  std::filesystem::path target_, tmp_;
  int fd_ = -1;
  bool committed_ = false;
};

// One-shot helpers.
void write_file_atomic(const std::filesystem::path& target, std::span<const std::byte> bytes);
void write_file_atomic(const std::filesystem::path& target, std::string_view text);

// The checks a command runs before any work, so that a bad output path fails first, with exit 4:
// a file's folder must exist and be a folder ("afile is a file, not a folder"); a results folder
// may be made, unless a file stands where it or one of its ancestors would be. `option` names the
// flag in the message ("-o"); IoError.
void check_output_file(const std::filesystem::path& target, const std::string& option = {});
void check_output_folder(const std::filesystem::path& dir, const std::string& option = {});

// Removes `*.tmp.<pid>.<n>` files left in `dir` by processes that no longer run (a killed run).
// Returns how many were removed.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir);

// Reads a whole file, refusing files above `max_bytes` before reading them. Throws IoError / InputError.
std::string read_text_file(const std::filesystem::path& path, std::size_t max_bytes);
std::vector<std::byte> read_binary_file(const std::filesystem::path& path, std::size_t max_bytes);

// `-` on the command line: the whole of stdin (a pipe too), and bytes to stdout. IoError / InputError.
std::string read_stdin_text(std::size_t max_bytes);
std::vector<std::byte> read_stdin_binary(std::size_t max_bytes);
void write_stdout(std::span<const std::byte> bytes);

// Default ceiling for input files (configurable per reader).
inline constexpr std::size_t kDefaultMaxFileBytes = std::size_t{1} << 30;

// Test hook: when the environment variable BAPBENCH_TEST_FAIL_BEFORE_RENAME names the target's file
// name, commit() raises SIGKILL on itself after writing the temporary file and before the rename,
// so tests can prove that an interrupted run leaves the old output intact.
inline constexpr const char* kFailBeforeRenameEnv = "BAPBENCH_TEST_FAIL_BEFORE_RENAME";

}  // namespace bap
