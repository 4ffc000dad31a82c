#pragma once
// Small readers for sysfs/procfs files that keep errno, so callers can say *why* a file failed.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bap::energy_impl {

struct FileText {
  std::string text;  // trimmed of trailing whitespace
  int error = 0;     // errno of the failing open/read; 0 on success
  bool ok() const { return error == 0; }
};

// Reads a small text file (sysfs attributes are at most a page). Never throws.
FileText read_small_file(const std::filesystem::path& path, std::size_t max_bytes = 1 << 20);

// "1234\n" -> 1234; empty when the text is not one unsigned decimal number.
std::optional<std::uint64_t> parse_u64(const std::string& text);
std::optional<std::int64_t> parse_i64(const std::string& text);
std::optional<double> parse_double(const std::string& text);

// "0-3,8,10-11" -> {0,1,2,3,8,10,11}; empty on malformed input.
std::vector<int> parse_cpu_list(const std::string& text);

// `root / "sys/class/powercap"` without dropping root when the second part starts with '/'.
std::filesystem::path under_root(const std::filesystem::path& root, const std::string& absolute);

// "EACCES (Permission denied)".
std::string errno_text(int err);

}  // namespace bap::energy_impl
