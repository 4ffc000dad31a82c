#include "bench/runner/codec_list.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "base/error.h"
#include "bench/runner/run_record.h"

namespace bap::bench {
namespace {

const CodecEntry* registered(const std::string& name) {
  for (const auto& e : codec_registry())
    if (e.name == name) return &e;
  return nullptr;
}

std::string known_names(const std::vector<std::string>& extra) {
  std::vector<std::string> names;
  for (const auto& e : codec_registry()) names.push_back(e.name);
  names.insert(names.end(), extra.begin(), extra.end());
  return fmt::format("{}", fmt::join(names, ", "));
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto at = s.find(sep, start);
    out.push_back(s.substr(start, at - start));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

}  // namespace

std::vector<CodecOptions> CodecChoice::grid(bool reduced) const {
  if (!entry) return {};
  std::vector<SweepDimension> sweep = entry->frontier_sweep;
  for (const auto& setting : settings) {
    // Not a structured binding: clang 14 (CI's sanitizer build) cannot capture one in the lambda.
    const std::string& option = setting.first;
    const auto& values = setting.second;
    auto it = std::find_if(sweep.begin(), sweep.end(), [&](const SweepDimension& d) { return d.option == option; });
    if (it != sweep.end()) {
      it->full = it->reduced = values;
    } else {
      sweep.push_back({option, values, values});
    }
  }
  return sweep_grid(sweep, reduced);
}

std::string CodecChoice::text() const {
  std::string s = name;
  for (const auto& [option, values] : settings) s += fmt::format(":{}={}", option, fmt::join(values, ","));
  return s;
}

std::vector<CodecChoice> parse_codec_list(const std::string& text, const std::string& flag,
                                          const std::vector<std::string>& extra_names) {
  std::vector<CodecChoice> out;
  const std::string syntax = "NAME[:OPTION=V[,V...]]..., e.g. quant-zstd:level=1,3,19";
  auto add_value = [&](const std::string& value) {
    CodecChoice& c = out.back();
    const OptionSpec* spec = c.entry->option(c.settings.back().first);
    try {
      spec->check(c.name, value);
    } catch (const UsageError& e) {
      throw UsageError(fmt::format("{}: {}", flag, e.what()));
    }
    c.settings.back().second.push_back(value);
  };
  auto add_setting = [&](const std::string& part) {
    CodecChoice& c = out.back();
    const auto eq = part.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError(fmt::format("{}: {}: '{}' is not OPTION=VALUE; allowed: {}", flag, c.name, part, syntax));
    const std::string option = part.substr(0, eq);
    if (!c.entry)
      throw UsageError(fmt::format("{}: {} takes no settings (it is a stream of the study, not a codec)", flag, c.name));
    if (!c.entry->option(option)) {
      std::vector<std::string> own;
      for (const auto& o : c.entry->options) own.push_back(o.name);
      throw UsageError(fmt::format("{}: {} has no option '{}' (its options: {})", flag, c.name, option,
                                   own.empty() ? std::string("none") : fmt::format("{}", fmt::join(own, ", "))));
    }
    if (std::any_of(c.settings.begin(), c.settings.end(), [&](const auto& s) { return s.first == option; }))
      throw UsageError(fmt::format("{}: {}: {} is given twice", flag, c.name, option));
    c.settings.push_back({option, {}});
    add_value(part.substr(eq + 1));
  };
  for (const std::string& item : split_list(text)) {
    const std::vector<std::string> parts = split(item, ':');
    const std::string& head = parts.front();
    const CodecEntry* entry = registered(head);
    const bool extra = std::find(extra_names.begin(), extra_names.end(), head) != extra_names.end();
    std::size_t first_setting = 1;
    if (entry || extra) {
      out.push_back({head, entry, {}});
    } else if (!out.empty() && !out.back().settings.empty() && head.find('=') == std::string::npos) {
      add_value(head);  // one more value of the setting before it
    } else if (!out.empty() && head.find('=') != std::string::npos) {
      first_setting = 0;
    } else {
      throw UsageError(fmt::format("{}: unknown codec '{}' (known: {}; settings: {})", flag, head,
                                   known_names(extra_names), syntax));
    }
    for (std::size_t i = first_setting; i < parts.size(); ++i) add_setting(parts[i]);
  }
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (out[i].name == out[j].name) throw UsageError(fmt::format("{}: {} is listed twice", flag, out[i].name));
  return out;
}

}  // namespace bap::bench
