#include "codecs/common/option_value.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "base/error.h"

namespace bap {

int parse_int_option(const std::string& codec, const std::string& key, const std::string& text, int lo, int hi) {
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size())
    throw UsageError(fmt::format("{}: option {}: '{}' is not an integer", codec, key, text));
  if (v < lo || v > hi) throw UsageError(fmt::format("{}: option {}: {} is outside {}..{}", codec, key, v, lo, hi));
  return v;
}

double parse_double_option(const std::string& codec, const std::string& key, const std::string& text, double lo,
                           double hi) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(v))
    throw UsageError(fmt::format("{}: option {}: '{}' is not a number", codec, key, text));
  if (v < lo || v > hi) throw UsageError(fmt::format("{}: option {}: {} is outside {}..{}", codec, key, v, lo, hi));
  return v;
}

bool parse_flag_option(const std::string& codec, const std::string& key, const std::string& text) {
  if (text == "1" || text == "true" || text.empty()) return true;
  if (text == "0" || text == "false") return false;
  throw UsageError(fmt::format("{}: option {}: '{}' is not a flag (1/true or 0/false)", codec, key, text));
}

}  // namespace bap
