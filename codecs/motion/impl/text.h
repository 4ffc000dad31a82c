#pragma once
// Line scanning and strict number parsing shared by the ASF, AMC and BVH readers.
#include <charconv>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"

namespace bap::impl {

// Yields lines with LF, CRLF or mixed endings; refuses lines longer than max_line and NUL bytes.
class LineScanner {
 public:
  LineScanner(std::string_view text, std::string file, std::size_t max_line)
      : text_(text), file_(std::move(file)), max_line_(max_line) {}

  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_no_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.size() > max_line_)
      fail("line is " + std::to_string(line.size()) + " bytes long, above the limit of " + std::to_string(max_line_));
    if (line.find('\0') != std::string_view::npos) fail("NUL byte in a text file");
    return true;
  }
  std::size_t line_no() const { return line_no_; }
  const std::string& file() const { return file_; }
  [[noreturn]] void fail(const std::string& reason) const { throw InputError::at_line(file_, line_no_, reason); }

 private:
  std::string_view text_;
  std::string file_;
  std::size_t max_line_;
  std::size_t pos_ = 0;
  std::size_t line_no_ = 0;
};

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// Splits on blanks into `out` (reused across calls, so no allocation per line once warm).
inline void split(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    std::size_t j = i;
    while (j < s.size() && !is_space(s[j])) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
}

// A finite decimal number, the whole token; NaN, Inf and trailing junk are refused.
inline bool parse_double(std::string_view tok, double& v) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return ec == std::errc() && p == tok.data() + tok.size() && std::isfinite(v);
}

inline double number_or_fail(const LineScanner& sc, std::string_view tok, std::string_view what) {
  double v;
  if (!parse_double(tok, v)) {
    std::string t(tok.substr(0, 40));
    sc.fail(std::string(what) + ": '" + t + "' is not a finite number");
  }
  return v;
}

inline bool parse_int(std::string_view tok, long long& v) {
  auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return ec == std::errc() && p == tok.data() + tok.size();
}

inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

}  // namespace bap::impl
