// bapbench codecs: every registered codec with its options and their defaults (like lzbench -l).
#include <fmt/format.h>

#include <memory>
#include <nlohmann/json.hpp>

#include "bench/cli/command.h"
#include "codecs/codec.h"

namespace bap::cli {
namespace {

struct CodecsArgs {
  bool json = false;
};

void run_codecs(const CodecsArgs& a) {
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& e : codec_registry()) {
      nlohmann::json opts = nlohmann::json::array();
      for (const auto& o : e.options)
        opts.push_back({{"name", o.name}, {"type", o.type}, {"default", o.default_value}, {"help", o.help}});
      j.push_back({{"name", e.name}, {"summary", e.summary}, {"extension", e.extension},
                   {"magic", fmt::format("0x{:08x}", e.magic)},
                   {"options", e.options.empty() ? nlohmann::json(nullptr) : opts},
                   {"frontier_sweep", static_cast<bool>(e.frontier_grid)}});
    }
    fmt::print("{}\n", j.dump(2));
    return;
  }
  for (const auto& e : codec_registry()) {
    fmt::print("{} ({}): {}\n", e.name, e.extension, e.summary);
    if (e.options.empty()) {
      fmt::print("  (options not documented)\n");
    } else {
      std::size_t w = 0;
      for (const auto& o : e.options) w = std::max(w, o.name.size() + o.type.size() + 3);
      for (const auto& o : e.options)
        fmt::print("  {:<{}}  {}{}\n", fmt::format("--{} {}", o.name, o.type), w, o.help,
                   o.default_value.empty() ? "" : fmt::format(" (default {})", o.default_value));
    }
    fmt::print("\n");
  }
  fmt::print("Pass options to `bapbench encode --codec NAME --OPTION VALUE`; `tables --codecs a,b` times only those.\n");
}

const Registration reg("codecs", "list every registered codec with its options and defaults",
                       [](CLI::App& sub) {
                         auto a = std::make_shared<CodecsArgs>();
                         sub.add_flag("--json", a->json, "print the list as JSON on stdout");
                         sub.callback([a] { run_codecs(*a); });
                       }, 5);

}  // namespace
}  // namespace bap::cli
