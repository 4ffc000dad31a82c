#include "codecs/common/option_spec.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "base/error.h"

namespace bap {
namespace {

std::string bound_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return fmt::format("{}", static_cast<long long>(v));
  return fmt::format("{:g}", v);
}

bool parse_integer(const std::string& text, long long& v) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  return !text.empty() && ec == std::errc{} && end == text.data() + text.size();
}

bool parse_number(const std::string& text, double& v) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  return !text.empty() && ec == std::errc{} && end == text.data() + text.size() && std::isfinite(v);
}

// "1"/"true"/"" (given bare) or "0"/"false".
int parse_flag(const std::string& text) {
  if (text == "1" || text == "true" || text.empty()) return 1;
  if (text == "0" || text == "false") return 0;
  return -1;
}

std::string range_text(const OptionSpec& s) {
  const bool lo = std::isfinite(s.min), hi = std::isfinite(s.max);
  if (lo && hi) return fmt::format("{}..{}", bound_text(s.min), bound_text(s.max));
  if (lo) return fmt::format("≥ {}", bound_text(s.min));
  if (hi) return fmt::format("≤ {}", bound_text(s.max));
  return "";
}

}  // namespace

std::string OptionSpec::type_label() const {
  switch (kind) {
    case OptionKind::integer: return "INT";
    case OptionKind::number: return value_name.empty() ? "FLOAT" : value_name;
    case OptionKind::flag: return "0|1";
    case OptionKind::choice: {
      if (!value_name.empty()) return value_name;
      std::string s;
      for (const auto& c : choices) s += (s.empty() ? "" : "|") + c;
      return s;
    }
    case OptionKind::text: break;
  }
  return value_name.empty() ? "TEXT" : value_name;
}

std::string OptionSpec::allowed() const {
  const std::string range = range_text(*this);
  switch (kind) {
    case OptionKind::integer: return range.empty() ? "an integer" : "an integer in " + range;
    case OptionKind::number: return range.empty() ? "a number" : "a number in " + range;
    case OptionKind::flag: return "0 or 1 (true or false)";
    case OptionKind::choice: {
      std::string s;
      for (const auto& c : choices) s += (s.empty() ? "" : ", ") + c;
      return "one of: " + s;
    }
    case OptionKind::text: break;
  }
  return value_name.empty() ? "text" : value_name;
}

void OptionSpec::check(const std::string& codec, const std::string& text) const {
  auto refuse = [&](const std::string& why) {
    throw UsageError(fmt::format("{}: --{}: '{}' {}; allowed: {}", codec, name, text, why, allowed()));
  };
  switch (kind) {
    case OptionKind::integer: {
      long long v = 0;
      if (!parse_integer(text, v)) refuse("is not an integer");
      if (static_cast<double>(v) < min || static_cast<double>(v) > max) refuse("is out of range");
      return;
    }
    case OptionKind::number: {
      double v = 0;
      if (!parse_number(text, v)) refuse("is not a number");
      if (v < min || v > max) refuse("is out of range");
      return;
    }
    case OptionKind::flag:
      if (parse_flag(text) < 0) refuse("is not a flag");
      return;
    case OptionKind::choice:
      for (const auto& c : choices)
        if (c == text) return;
      refuse("is not a choice");
      return;
    case OptionKind::text: return;  // the codec checks its own syntax
  }
}

OptionSpec int_option(std::string name, std::string default_value, double min, double max, std::string help) {
  OptionSpec s{std::move(name), OptionKind::integer, std::move(default_value), std::move(help)};
  s.min = min;
  s.max = max;
  return s;
}

OptionSpec number_option(std::string name, std::string value_name, std::string default_value, double min, double max,
                         std::string help) {
  OptionSpec s{std::move(name), OptionKind::number, std::move(default_value), std::move(help)};
  s.min = min;
  s.max = max;
  s.value_name = std::move(value_name);
  return s;
}

OptionSpec flag_option(std::string name, bool default_on, std::string help) {
  return {std::move(name), OptionKind::flag, default_on ? "1" : "0", std::move(help)};
}

OptionSpec choice_option(std::string name, std::vector<std::string> choices, std::string default_value,
                         std::string help) {
  OptionSpec s{std::move(name), OptionKind::choice, std::move(default_value), std::move(help)};
  s.choices = std::move(choices);
  return s;
}

OptionSpec text_option(std::string name, std::string value_name, std::string default_value, std::string help) {
  OptionSpec s{std::move(name), OptionKind::text, std::move(default_value), std::move(help)};
  s.value_name = std::move(value_name);
  return s;
}

OptionValues::OptionValues(std::string codec, const std::vector<OptionSpec>& specs, const CodecOptions& given)
    : codec_(std::move(codec)), specs_(&specs), given_(given) {
  for (const auto& [k, v] : given_) {
    const OptionSpec* found = nullptr;
    for (const auto& s : specs)
      if (s.name == k) found = &s;
    if (!found) {
      std::string known;
      for (const auto& s : specs) known += (known.empty() ? "--" : ", --") + s.name;
      throw UsageError(fmt::format("{}: unknown option --{} (its options: {})", codec_, k,
                                   known.empty() ? "none" : known));
    }
    found->check(codec_, v);
  }
}

const OptionSpec& OptionValues::spec(const std::string& name) const {
  for (const auto& s : *specs_)
    if (s.name == name) return s;
  throw std::logic_error(codec_ + " reads an option it does not declare: " + name);
}

const std::string& OptionValues::raw(const std::string& name) const {
  const auto it = given_.find(name);
  return it != given_.end() ? it->second : spec(name).default_value;
}

int OptionValues::integer(const std::string& name) const {
  long long v = 0;
  if (spec(name).kind != OptionKind::integer || !parse_integer(raw(name), v))
    throw std::logic_error(codec_ + ": --" + name + " has no integer value here (check given() first)");
  return static_cast<int>(v);
}

double OptionValues::number(const std::string& name) const {
  double v = 0;
  if (spec(name).kind != OptionKind::number || !parse_number(raw(name), v))
    throw std::logic_error(codec_ + ": --" + name + " has no number value here");
  return v;
}

bool OptionValues::flag(const std::string& name) const {
  const int v = spec(name).kind == OptionKind::flag ? parse_flag(raw(name)) : -1;
  if (v < 0) throw std::logic_error(codec_ + ": --" + name + " is not a flag");
  return v == 1;
}

const std::string& OptionValues::text(const std::string& name) const {
  const OptionKind k = spec(name).kind;
  if (k != OptionKind::choice && k != OptionKind::text) throw std::logic_error(codec_ + ": --" + name + " is not text");
  return raw(name);
}

std::vector<CodecOptions> sweep_grid(const std::vector<SweepDimension>& sweep, bool reduced) {
  std::vector<CodecOptions> grid{{}};
  for (const auto& d : sweep) {
    std::vector<CodecOptions> next;
    for (const auto& point : grid)
      for (const auto& v : reduced ? d.reduced : d.full) {
        CodecOptions o = point;
        if (!v.empty()) o[d.option] = v;
        next.push_back(std::move(o));
      }
    grid = std::move(next);
  }
  return sweep.empty() ? std::vector<CodecOptions>{} : grid;
}

std::vector<std::string> geometric_values(double first, double last, double factor) {
  std::vector<std::string> v;
  for (double x = first; x <= last; x *= factor) v.push_back(fmt::format("{:g}", x));
  return v;
}

}  // namespace bap
