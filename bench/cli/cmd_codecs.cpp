// bapbench codecs: every registered codec with its options and their defaults (like lzbench -l).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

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
      for (const auto& o : e.options) {
        nlohmann::json oj = {{"name", o.name},       {"type", o.type_label()}, {"default", o.default_value},
                             {"help", o.help},       {"allowed", o.allowed()}, {"decode", o.decode}};
        if (o.kind == OptionKind::choice) oj["choices"] = o.choices;
        if (o.kind == OptionKind::integer || o.kind == OptionKind::number) {
          if (std::isfinite(o.min)) oj["min"] = o.min;
          if (std::isfinite(o.max)) oj["max"] = o.max;
        }
        opts.push_back(std::move(oj));
      }
      nlohmann::json sweep = nlohmann::json::array();
      for (const auto& d : e.frontier_sweep) sweep.push_back({{"option", d.option}, {"full", d.full}, {"reduced", d.reduced}});
      nlohmann::json libraries = nlohmann::json::object(), rows = nlohmann::json::array();
      for (const auto& [name, version] : e.libraries) libraries[name] = version;
      for (const auto& r : e.study_rows)
        rows.push_back({{"label", r.label}, {"title", r.title}, {"table1", r.table1}, {"table2", r.table2},
                        {"budget", r.budget}, {"fits_budget", r.fits_budget}});
      j.push_back({{"name", e.name},
                   {"summary", e.summary},
                   {"extension", e.extension},
                   {"magic", fmt::format("0x{:08x}", e.magic)},
                   {"options", opts},
                   {"frontier_sweep", sweep},
                   {"frontier_points", e.frontier_grid(false).size()},
                   {"frontier_points_reduced", e.frontier_grid(true).size()},
                   {"peer", e.peer},
                   {"libraries", libraries},
                   {"study_rows", rows},
                   {"sample_cost", e.create({})->sample_cost()},
                   {"capabilities",
                    {{"decoder_paths", e.decoder_choice ? nlohmann::json(e.decoder_choice.paths) : nlohmann::json(nullptr)},
                     {"traffic_counter", static_cast<bool>(e.count_traffic)}}}});
    }
    fmt::print("{}\n", j.dump(2));
    return;
  }
  for (const auto& e : codec_registry()) {
    fmt::print("{} ({}): {}\n", e.name, e.extension, e.summary);
    std::size_t w = 0;
    for (const auto& o : e.options) w = std::max(w, o.name.size() + o.type_label().size() + 3);
    for (const auto& o : e.options)
      fmt::print("  {:<{}}  {}{}{}\n", fmt::format("--{} {}", o.name, o.type_label()), w, o.help,
                 o.default_value.empty() ? "" : fmt::format(" (default {})", o.default_value),
                 o.kind == OptionKind::integer || o.kind == OptionKind::number ? fmt::format("; {}", o.allowed()) : "");
    std::vector<std::string> can;
    if (e.decoder_choice) can.push_back("decoder loops " + fmt::format("{}", fmt::join(e.decoder_choice.paths, ", ")));
    if (e.count_traffic) can.push_back("counting decoder (bus model)");
    if (!e.frontier_sweep.empty()) can.push_back(fmt::format("frontier sweep of {} points", e.frontier_grid(false).size()));
    if (!can.empty()) fmt::print("  can: {}\n", fmt::join(can, "; "));
    fmt::print("\n");
  }
  fmt::print("Pass options to `bapbench encode --codec NAME --OPTION VALUE` (decode options to `bapbench decode`);\n"
             "`tables --codecs a,b` times only those.\n");
}

const Registration reg("codecs", "list every registered codec with its options and defaults",
                       [](CLI::App& sub) {
                         auto a = std::make_shared<CodecsArgs>();
                         sub.add_flag("--json", a->json, "print the list as JSON on stdout");
                         sub.callback([a] { run_codecs(*a); });
                       }, 5);

}  // namespace
}  // namespace bap::cli
