#include "base/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "base/error.h"

namespace bap {
namespace fs = std::filesystem;

namespace {
std::string errno_text() { return std::strerror(errno); }

fs::path temp_name(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  fs::path t = target;
  t += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return t;
}

void write_all(int fd, const char* data, std::size_t size, const fs::path& path) {
  while (size > 0) {
    ssize_t w = ::write(fd, data, size);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw IoError(path.string(), "write failed: " + errno_text());
    }
    data += w;
    size -= static_cast<std::size_t>(w);
  }
}
}  // namespace

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {}

AtomicFile::~AtomicFile() = default;

void AtomicFile::write(std::span<const std::byte> bytes) {
  buffer_.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

void AtomicFile::commit() {
  if (committed_) return;
  const std::string data = buffer_.str();
  check_output_file(target_);
  const fs::path tmp = temp_name(target_);
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(tmp.string(), "cannot create temporary file: " + errno_text());
  try {
    write_all(fd, data.data(), data.size(), tmp);
    if (::fsync(fd) != 0) throw IoError(tmp.string(), "fsync failed: " + errno_text());
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw IoError(tmp.string(), "close failed: " + errno_text());
  }
  if (const char* hook = std::getenv(kFailBeforeRenameEnv); hook && target_.filename() == hook) {
    ::raise(SIGKILL);  // test hook: die with the temporary written and the target untouched
  }
  if (::rename(tmp.c_str(), target_.c_str()) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    throw IoError(target_.string(), std::string("rename failed: ") + std::strerror(e));
  }
  committed_ = true;
}

namespace {
// The nearest ancestor of `p` that exists ("" for the working folder).
fs::path existing_ancestor(fs::path p) {
  std::error_code ec;
  while (!p.empty() && !fs::exists(p, ec)) p = p.parent_path();
  return p;
}
}  // namespace

void check_output_file(const fs::path& target, const std::string& option) {
  const std::string what = option.empty() ? std::string() : " (" + option + ")";
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw IoError(target.string(), "is a folder, not a file" + what);
  const fs::path dir = target.parent_path();
  const fs::path found = existing_ancestor(dir);
  if (!found.empty() && !fs::is_directory(found, ec))
    throw IoError(target.string(), found.string() + " is a file, not a folder" + what);
  if (found != dir) throw IoError(target.string(), "the folder " + dir.string() + " does not exist" + what);
}

void check_output_folder(const fs::path& dir, const std::string& option) {
  const std::string what = option.empty() ? std::string() : " (" + option + ")";
  const fs::path found = existing_ancestor(dir);
  std::error_code ec;
  if (found.empty() || fs::is_directory(found, ec)) return;
  if (found == dir) throw IoError(dir.string(), "exists and is not a folder" + what);
  throw IoError(dir.string(), found.string() + " is a file, not a folder" + what);
}

void write_file_atomic(const fs::path& target, std::span<const std::byte> bytes) {
  AtomicFile f(target);
  f.write(bytes);
  f.commit();
}

void write_file_atomic(const fs::path& target, std::string_view text) {
  AtomicFile f(target);
  f.write(text);
  f.commit();
}

std::size_t remove_stale_temporaries(const fs::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const auto at = name.rfind(".tmp.");
    if (at == std::string::npos) continue;
    const std::string rest = name.substr(at + 5);
    const auto dot = rest.find('.');
    if (dot == std::string::npos) continue;
    const std::string pid_text = rest.substr(0, dot);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // its writer may still be at work
    if (fs::remove(e.path(), ec)) ++removed;
  }
  return removed;
}

namespace {
template <class Out>
Out read_file(const fs::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path.string(), "no such file");
  if (fs::is_directory(path, ec)) throw IoError(path.string(), "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string(), "cannot open: " + errno_text());
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  if (size > max_bytes)
    throw InputError::whole_file(path.string(), "file is " + std::to_string(size) + " bytes, above the limit of " +
                                                    std::to_string(max_bytes) + " bytes");
  in.seekg(0, std::ios::beg);
  Out out(static_cast<std::size_t>(size), typename Out::value_type{});
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(size));
  if (static_cast<std::uint64_t>(in.gcount()) != size) throw IoError(path.string(), "short read");
  return out;
}
}  // namespace

namespace {
// stdin may be a pipe: read in chunks, refusing more than max_bytes.
template <class Out>
Out read_fd0(std::size_t max_bytes) {
  Out out;
  char chunk[1 << 16];
  while (true) {
    const ssize_t r = ::read(0, chunk, sizeof chunk);
    if (r < 0) {
      if (errno == EINTR) continue;
      throw IoError("<stdin>", "read failed: " + errno_text());
    }
    if (r == 0) break;
    if (out.size() + static_cast<std::size_t>(r) > max_bytes)
      throw InputError::whole_file("<stdin>", "more than the limit of " + std::to_string(max_bytes) + " bytes");
    const auto* p = reinterpret_cast<const typename Out::value_type*>(chunk);
    out.insert(out.end(), p, p + r);
  }
  return out;
}
}  // namespace

std::string read_stdin_text(std::size_t max_bytes) { return read_fd0<std::string>(max_bytes); }
std::vector<std::byte> read_stdin_binary(std::size_t max_bytes) { return read_fd0<std::vector<std::byte>>(max_bytes); }

void write_stdout(std::span<const std::byte> bytes) {
  write_all(1, reinterpret_cast<const char*>(bytes.data()), bytes.size(), "<stdout>");
}

std::string read_text_file(const fs::path& path, std::size_t max_bytes) {
  return read_file<std::string>(path, max_bytes);
}
std::vector<std::byte> read_binary_file(const fs::path& path, std::size_t max_bytes) {
  return read_file<std::vector<std::byte>>(path, max_bytes);
}

}  // namespace bap

namespace bap {

StreamedFile::StreamedFile(fs::path target) : target_(std::move(target)) {
  static std::atomic<unsigned> counter{0};
  tmp_ = target_;
  tmp_ += ".tmp." + std::to_string(::getpid()) + ".s" + std::to_string(counter++);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError(tmp_.string(), "cannot create temporary file: " + errno_text());
}

StreamedFile::~StreamedFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(tmp_.c_str());
}

void StreamedFile::write(std::string_view text) { write_all(fd_, text.data(), text.size(), tmp_); }

void StreamedFile::append(StreamedFile& other) {
  const int in = ::open(other.tmp_.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) throw IoError(other.tmp_.string(), "cannot reopen: " + errno_text());
  char buf[1 << 16];
  for (;;) {
    const ssize_t r = ::read(in, buf, sizeof buf);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      ::close(in);
      throw IoError(other.tmp_.string(), "read failed: " + errno_text());
    }
    if (r == 0) break;
    write(std::string_view(buf, static_cast<std::size_t>(r)));
  }
  ::close(in);
}

void StreamedFile::commit() {
  check_output_file(target_);
  if (::fsync(fd_) != 0) throw IoError(tmp_.string(), "fsync failed: " + errno_text());
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw IoError(tmp_.string(), "close failed: " + errno_text());
  if (const char* hook = std::getenv(kFailBeforeRenameEnv); hook && target_.filename() == hook) ::raise(SIGKILL);
  if (::rename(tmp_.c_str(), target_.c_str()) != 0) throw IoError(target_.string(), "rename failed: " + errno_text());
  committed_ = true;
}

}  // namespace bap
