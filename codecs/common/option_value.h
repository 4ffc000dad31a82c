#pragma once
// The values of codec options (`--opt key=value`): whole text only, finite, in range; anything else
// is a UsageError "<codec>: option <key>: ...".
#include <limits>
#include <string>

namespace bap {

int parse_int_option(const std::string& codec, const std::string& key, const std::string& text,
                     int lo = std::numeric_limits<int>::min(), int hi = std::numeric_limits<int>::max());
double parse_double_option(const std::string& codec, const std::string& key, const std::string& text,
                           double lo = -std::numeric_limits<double>::infinity(),
                           double hi = std::numeric_limits<double>::infinity());
// "1"/"true"/"" (given bare) or "0"/"false".
bool parse_flag_option(const std::string& codec, const std::string& key, const std::string& text);

}  // namespace bap
