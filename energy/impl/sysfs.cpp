#include "energy/impl/sysfs.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <charconv>
#include <cstring>

namespace bap::energy_impl {

FileText read_small_file(const std::filesystem::path& path, std::size_t max_bytes) {
  FileText out;
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    out.error = errno;
    return out;
  }
  char buf[4096];
  while (out.text.size() < max_bytes) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      out.error = errno;
      break;
    }
    if (n == 0) break;
    out.text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  while (!out.text.empty() && (out.text.back() == '\n' || out.text.back() == ' ' || out.text.back() == '\t' ||
                               out.text.back() == '\r'))
    out.text.pop_back();
  return out;
}

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\n')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}
}  // namespace

std::optional<std::uint64_t> parse_u64(const std::string& text) {
  auto s = trim(text);
  std::uint64_t v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || p != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_i64(const std::string& text) {
  auto s = trim(text);
  std::int64_t v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || p != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

std::optional<double> parse_double(const std::string& text) {
  std::string s(trim(text));
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(s.c_str(), &end);
  if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<int> parse_cpu_list(const std::string& text) {
  std::vector<int> cpus;
  std::string_view s = trim(text);
  while (!s.empty()) {
    auto comma = s.find(',');
    std::string_view part = s.substr(0, comma);
    s = comma == std::string_view::npos ? std::string_view{} : s.substr(comma + 1);
    auto dash = part.find('-');
    int a = 0, b = 0;
    auto first = part.substr(0, dash);
    if (std::from_chars(first.data(), first.data() + first.size(), a).ec != std::errc{}) return {};
    b = a;
    if (dash != std::string_view::npos) {
      auto second = part.substr(dash + 1);
      if (std::from_chars(second.data(), second.data() + second.size(), b).ec != std::errc{}) return {};
    }
    if (a < 0 || b < a || b - a > 65536) return {};
    for (int c = a; c <= b; ++c) cpus.push_back(c);
  }
  return cpus;
}

std::filesystem::path under_root(const std::filesystem::path& root, const std::string& absolute) {
  std::string rel = absolute;
  while (!rel.empty() && rel.front() == '/') rel.erase(rel.begin());
  return root / rel;
}

std::string errno_text(int err) {
  const char* name = nullptr;
  switch (err) {
    case EACCES: name = "EACCES"; break;
    case EPERM: name = "EPERM"; break;
    case ENOENT: name = "ENOENT"; break;
    case ENODEV: name = "ENODEV"; break;
    case EOPNOTSUPP: name = "EOPNOTSUPP"; break;
    case EINVAL: name = "EINVAL"; break;
    case EBUSY: name = "EBUSY"; break;
    case EMFILE: name = "EMFILE"; break;
    case EIO: name = "EIO"; break;
    case ENXIO: name = "ENXIO"; break;
    case E2BIG: name = "E2BIG"; break;
    case ESRCH: name = "ESRCH"; break;
    case EISDIR: name = "EISDIR"; break;
    default: break;
  }
  std::string desc = std::strerror(err);
  return name ? std::string(name) + " (" + desc + ")" : "errno " + std::to_string(err) + " (" + desc + ")";
}

}  // namespace bap::energy_impl
