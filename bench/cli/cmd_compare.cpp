// bapbench compare: `tables` runs (two machines, or before and after a change), cell by cell, with
// confidence intervals and verdicts.
#include <fmt/format.h>

#include "bench/cli/command.h"
#include "base/atomic_file.h"
#include "reports/compare.h"

namespace bap::cli {
namespace {

struct CompareArgs {
  std::vector<std::string> runs;
  std::string out = "compare.csv";
  double threshold_pct = 3;
  bool json = false, markdown = false;
  std::string adjust = "auto";
  std::vector<std::string> noise_runs;
};

const Registration reg(
    "compare", "compare decode costs of `tables` runs: ratio B/A with a 95 % CI and a verdict per cell",
    [](CLI::App& sub) {
      auto a = std::make_shared<CompareArgs>();
      sub.add_option("runs", a->runs, "two or more `tables` output folders; each is compared with the first (A)")
          ->required()
          ->expected(2, -1)
          ->type_name("DIR")->check(existing_dir("RUN"));
      sub.add_option("-o,--out,--output", a->out, "CSV to write")->type_name("FILE")->capture_default_str();
      sub.add_option("--threshold", a->threshold_pct,
                     "noise floor in %: `faster`/`slower` need the whole 95 % interval beyond it")
          ->capture_default_str()
          ->check(CLI::Range(0.0, 1000.0));
      sub.add_option("--adjust", a->adjust,
                     "divide each ratio by the speed probe's (same clip and meter) before the verdict: auto (when both "
                     "runs ran on one CPU type), always, never")
          ->capture_default_str()
          ->type_name("auto|always|never")
          ->check(CLI::IsMember({"auto", "always", "never"}));
      sub.add_option("--noise-runs", a->noise_runs,
                     "comma-separated `tables` folders of one binary on this machine, none of them compared: each "
                     "cell's interval is widened by the spread between their medians (the shift between runs that "
                     "one run cannot see); at least 2, better 4 or more")
          ->delimiter(',')
          ->type_name("DIR,DIR,...")
          ->check(existing_dir("--noise-runs"));
      auto* j = sub.add_flag("--json", a->json, "print the comparison as JSON instead of the text table");
      sub.add_flag("--markdown", a->markdown, "print the comparison as a Markdown table")->excludes(j);
      sub.callback([a] {
        std::vector<std::filesystem::path> dirs(a->runs.begin(), a->runs.end());
        report::CompareOptions o;
        o.threshold = a->threshold_pct / 100;
        o.adjust = a->adjust == "always"  ? report::ProbeAdjust::always
                   : a->adjust == "never" ? report::ProbeAdjust::never
                                          : report::ProbeAdjust::automatic;
        o.noise_runs.assign(a->noise_runs.begin(), a->noise_runs.end());
        report::Comparison c = report::compare_runs(dirs, o);
        c.table().write(a->out);
        if (a->json) fmt::print("{}\n", c.json().dump(2));
        else if (a->markdown) fmt::print("{}", c.markdown());
        else fmt::print("{}wrote {} ({} cells)\n", c.text(), a->out, c.cells.size());
      });
    },
    60);

}  // namespace
}  // namespace bap::cli
