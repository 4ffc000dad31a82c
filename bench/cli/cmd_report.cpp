// bapbench report: one offline HTML page over many `tables` / `frontier` runs (reports/report.h).
#include <fmt/format.h>

#include <filesystem>

#include "base/error.h"
#include "bench/cli/build_info.h"
#include "bench/cli/command.h"
#include "reports/report.h"

namespace bap::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> runs, compares, profiles;
  std::string out = "out/report", git;
  std::size_t permutations = 199;
  double max_p = 0.05, floor_pct = 5;
  bool force = false;
};

const Registration reg(
    "report",
    "one offline HTML page (DIR/index.html) over many runs: Tables 1–3, the frontier, machines side by side, "
    "commits with change points, every machine.json",
    [](CLI::App& sub) {
      auto a = std::make_shared<ReportArgs>();
      sub.add_option("runs", a->runs, "`tables` or `frontier` output folders (several machines, several commits)")
          ->required()
          ->type_name("RUN");
      sub.add_option("-o,--out", a->out, "folder to write index.html into (created when missing)")
          ->type_name("DIR")
          ->capture_default_str();
      sub.add_option("--compare", a->compares,
                     "compare.csv or `compare --json` output (or a duet result in the same columns): each verdict and "
                     "interval beside the cell and run it names; comma-separated or repeated")
          ->delimiter(',')
          ->type_name("FILE");
      sub.add_option("--profile", a->profiles,
                     "callgrind counts of one commit: COMMIT=FILE, FILE a `bapbench profile` CSV (build/profile.csv); "
                     "repeated, one per commit")
          ->type_name("COMMIT=FILE");
      sub.add_option("--git", a->git,
                     "order the commits by this repository's history (git rev-list --topo-order); default: the order "
                     "the runs are given in")
          ->type_name("DIR");
      sub.add_option("--permutations", a->permutations,
                     "permutations of the E-divisive significance test per change point (the smallest p is 1/(N+1))")
          ->capture_default_str()
          ->check(CLI::Range(std::size_t{19}, std::size_t{100000}));
      sub.add_option("--max-p", a->max_p, "significance level of a change point")
          ->capture_default_str()
          ->check(CLI::Range(0.0001, 0.5));
      sub.add_option("--change-floor", a->floor_pct,
                     "a significant change of less than this % between the medians either side is listed apart, "
                     "as below the floor")
          ->capture_default_str()
          ->check(CLI::Range(0.0, 1000.0));
      sub.add_flag("--force", a->force, "replace DIR/index.html even when it is not a bapbench report");
      sub.footer(
          "Example, from the default clips (docs/results/report.md):\n"
          "  bapbench tables --out out/a && bapbench report out/a -o out/report   # then open out/report/index.html\n"
          "  bapbench report out/epyc out/graviton --compare compare.csv -o out/machines\n"
          "  bapbench report out/c1 out/c2 out/c3 out/c4 out/c5 --git . -o out/history\n"
          "The page is one file: its data, plotting code and styles are inside it, and it makes no network request.");
      sub.callback([a] {
        report::ReportOptions o;
        o.runs.assign(a->runs.begin(), a->runs.end());
        o.compares.assign(a->compares.begin(), a->compares.end());
        for (const auto& p : a->profiles) {
          const auto eq = p.find('=');
          if (eq == std::string::npos || eq == 0 || eq + 1 == p.size())
            throw UsageError(fmt::format("report: --profile: '{}' is not COMMIT=FILE", p));
          o.profiles.emplace_back(p.substr(0, eq), p.substr(eq + 1));
        }
        if (!a->git.empty()) o.git = a->git;
        o.change_points.permutations = a->permutations;
        o.change_points.max_p = a->max_p;
        o.change_points.min_magnitude = a->floor_pct / 100;
        o.force = a->force;
        o.command = command_line();
        o.bapbench_version = BAPBENCH_VERSION;
        o.bapbench_commit = build_commit();
        const std::filesystem::path page = report::write_report(a->out, o);
        fmt::print("wrote {} ({} runs, {} bytes)\n", page.string(), o.runs.size(), std::filesystem::file_size(page));
      });
    },
    65);

}  // namespace
}  // namespace bap::cli
