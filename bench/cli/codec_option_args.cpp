#include "bench/cli/codec_option_args.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <set>
#include <vector>

#include "base/error.h"

namespace bap::cli {

void CodecOptionArgs::add(CLI::App& sub, bool decode_options_only) {
  decode_only_ = decode_options_only;
  struct Declared {
    std::vector<std::string> codecs;
    std::vector<const OptionSpec*> specs;
  };
  std::map<std::string, Declared> by_name;
  std::vector<std::string> order;
  for (const auto& e : codec_registry())
    for (const auto& o : e.options) {
      if (decode_options_only && !o.decode) continue;
      auto [it, fresh] = by_name.try_emplace(o.name);
      if (fresh) order.push_back(o.name);
      it->second.codecs.push_back(e.name);
      it->second.specs.push_back(&o);
    }
  for (const auto& name : order) {
    const Declared& d = by_name.at(name);
    std::string type = d.specs.front()->type_label();
    bool same_help = true;
    for (const OptionSpec* s : d.specs) {
      if (s->type_label() != type) type = "VALUE";
      same_help = same_help && s->help == d.specs.front()->help;
    }
    std::string help;
    if (same_help) {
      help = fmt::format("{}: {}", fmt::join(d.codecs, ", "), d.specs.front()->help);
    } else {
      for (std::size_t i = 0; i < d.specs.size(); ++i)
        help += fmt::format("{}{}: {}", i ? "; " : "", d.codecs[i], d.specs[i]->help);
    }
    CLI::Option* opt = d.specs.front()->kind == OptionKind::flag
                           ? sub.add_flag("--" + name, values_[name], help + " (bare = 1; --" + name + " 0 or --" + name + "=0)")
                           : sub.add_option("--" + name, values_[name], help)->type_name(type);
    flags_[name] = opt;
  }
}

void CodecOptionArgs::join_flag_values(std::vector<std::string>& args) {
  std::set<std::string> flags;
  for (const auto& e : codec_registry())
    for (const auto& o : e.options)
      if (o.kind == OptionKind::flag) flags.insert("--" + o.name);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& v = i + 1 < args.size() ? args[i + 1] : std::string();
    if (flags.count(args[i]) && (v == "0" || v == "1" || v == "true" || v == "false")) {
      out.push_back(args[i] + "=" + v);
      ++i;
    } else {
      out.push_back(args[i]);
    }
  }
  args = std::move(out);
}

bool CodecOptionArgs::given(const std::string& name) const {
  const auto it = flags_.find(name);
  return it != flags_.end() && it->second->count() > 0;
}

std::string CodecOptionArgs::value(const std::string& name) const {
  return given(name) ? values_.at(name) : std::string();
}

CodecOptions CodecOptionArgs::for_codec(const CodecEntry& entry) const {
  CodecOptions out;
  for (const auto& [name, opt] : flags_) {
    if (opt->count() == 0) continue;
    const OptionSpec* spec = entry.option(name);
    if (!spec || (decode_only_ && !spec->decode)) {
      std::vector<std::string> own;
      for (const auto& o : entry.options)
        if (!decode_only_ || o.decode) own.push_back("--" + o.name);
      throw UsageError(fmt::format("--{}: {} {} no such option ({}: {})", name, entry.name,
                                   decode_only_ ? "streams have" : "has", decode_only_ ? "its decode options" : "its options",
                                   own.empty() ? std::string("none") : fmt::format("{}", fmt::join(own, ", "))));
    }
    // A bare flag reads "true"; the codec's declaration checks every value.
    out[name] = values_.at(name);
  }
  return out;
}

}  // namespace bap::cli
