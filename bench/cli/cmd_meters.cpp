// bapbench meters: what this machine can measure, and why not where it can't.
#include <fmt/format.h>

#include <memory>

#include "bench/cli/command.h"
#include "base/atomic_file.h"
#include "energy/meter_survey.h"

namespace bap::cli {
namespace {

struct MetersArgs {
  bool json = false;
  std::string root = "/";
  std::string sysfs_root;  // empty: <root>/sys
  std::string events;
  std::string force_rapl;
  std::string output;
};

void run_meters(const MetersArgs& a) {
  MeterSurveyOptions opt;
  opt.root = a.root;
  opt.sysfs_root = a.sysfs_root;
  if (!a.events.empty()) {
    std::string cur;
    for (char c : a.events + ",") {
      if (c == ',') {
        if (!cur.empty()) opt.events.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
  }
  if (!a.force_rapl.empty()) opt.force_rapl = parse_rapl_source(a.force_rapl);
  MeterSurvey probe = survey_meters(opt);
  std::string text = a.json ? probe.to_json().dump(2) + "\n" : probe.to_text();
  if (!a.output.empty()) write_file_atomic(a.output, text);
  else fmt::print("{}", text);
}

const Registration reg(
    "meters", "list every meter and default counter event on this machine: available or not, and why",
    [](CLI::App& sub) {
      auto a = std::make_shared<MetersArgs>();
      sub.add_flag("--json", a->json, "print the same as JSON");
      sub.add_option("--root", a->root, "read sysfs/procfs under this root (fixture trees); counters still probe this machine")
          ->type_name("DIR")
          ->capture_default_str();
      sub.add_option("--sysfs-root", a->sysfs_root,
                     "read hwmon and power_supply under this sysfs folder (default: <--root>/sys, i.e. /sys)")
          ->type_name("DIR")
          ->check(existing_dir("--sysfs-root"));
      sub.add_option("--events", a->events, "comma-separated counter events to probe (default: cycles, instructions, "
                                            "ref-cycles, cache-misses, branch-misses, perf::TASK-CLOCK)")
          ->type_name("LIST");
      sub.add_option("--rapl", a->force_rapl, "probe only this RAPL source: powercap, perf or msr")->type_name("SOURCE");
      sub.add_option("-o,--out,--output", a->output, "write to this file (atomically) instead of stdout")->type_name("FILE");
      sub.callback([a] { run_meters(*a); });
    },
    80);

}  // namespace
}  // namespace bap::cli
