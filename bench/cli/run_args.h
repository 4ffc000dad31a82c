#pragma once
// The option groups `tables`, `frontier` and `search` share, each declared once: the clips to run
// (--data, --clips, --shard, --keep-going, --length-unit), the meters, the energy profiles,
// --progress and --time-limit, and the record of every option for machine.json.
#include <CLI/CLI.hpp>
#include <string>

#include "bench/cli/length_unit_arg.h"
#include "bench/runner/corpus.h"
#include "bench/runner/runner.h"
#include "reports/machine_report.h"

namespace bap::cli {

struct CorpusArgs {
  std::string data;  // empty: the installed or source data/
  std::string clips, shard = "1/1";
  bool keep_going = false;
  LengthUnitArg length_unit;
  bench::ClipReading reading;  // --asf, --source-fps, --frames, --levels, as the motion commands take them

  void add(CLI::App& sub);
  // The clips selected, with the files discovery skipped reported on stderr (--keep-going).
  bench::ClipSelection select() const;
};

struct MeterArgs {
  std::string meters = "perf,rapl";
  std::string sysfs_root = "/sys";
  double energy_window = 60;  // seconds of each hwmon/battery work window and idle window
  // --meters, --sysfs-root, --energy-window.
  void add(CLI::App& sub);
  // Checks the list (UsageError naming a meter it does not know) and sets the runner's meters.
  void apply(bench::RunnerOptions& ro) const;
};

// --sysfs-root DIR: where hwmon and power_supply are read, so that a fixture tree can stand in for a machine.
void add_sysfs_root_option(CLI::App& sub, std::string& dir);
// --energy-window S: seconds of each work window and each idle window of the hwmon and battery meters.
void add_energy_window_option(CLI::App& sub, double& seconds);

// --wnic-profile and --cpu-profile (NAME|FILE under energy/profiles).
struct ProfileArgs {
  std::string wnic = "paper-eq10", cpu = "auto";
  void add(CLI::App& sub);
};

// --out DIR, with the command's default.
void add_out_option(CLI::App& sub, std::string& out);
// --progress auto|always|never ("auto" by default).
void add_progress_option(CLI::App& sub, std::string& mode);
// --time-limit SECONDS (default 0: none).
void add_time_limit_option(CLI::App& sub, double& seconds);

// Every option of the command as parsed: the value given, or the default (so options added later are recorded too).
report::RunOptions options_of(const CLI::App& app);

}  // namespace bap::cli
