// bapbench compare: `tables` runs from different machines, side by side.
#include <fmt/format.h>

#include "bench/cli/command.h"
#include "reports/compare.h"

namespace bap::cli {
namespace {

struct CompareArgs {
  std::vector<std::string> runs;
  std::string out = "compare.csv";
};

const Registration reg(
    "compare", "compare decode cycles, energy and time of `tables` runs made on different CPUs",
    [](CLI::App& sub) {
      auto a = std::make_shared<CompareArgs>();
      sub.add_option("runs", a->runs, "two or more `tables` output folders; ratios are to the first")
          ->required()
          ->expected(2, -1)
          ->check(CLI::ExistingDirectory);
      sub.add_option("-o,--output", a->out, "CSV to write")->capture_default_str();
      sub.callback([a] {
        std::vector<std::filesystem::path> dirs(a->runs.begin(), a->runs.end());
        report::CsvTable t = report::compare_runs(dirs);
        t.write(a->out);
        fmt::print("{}", report::compare_text(t));
        fmt::print("wrote {} ({} rows)\n", a->out, t.rows().size());
      });
    },
    60);

}  // namespace
}  // namespace bap::cli
