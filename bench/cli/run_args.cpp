#include "bench/cli/run_args.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "base/error.h"
#include "base/resources.h"
#include "bench/cli/command.h"
#include "bench/cli/motion_args.h"
#include "bench/runner/run_record.h"

namespace bap::cli {

void CorpusArgs::add(CLI::App& sub) {
  sub.add_option("--data", data,
                 "folder with clips.csv, or with .amc (SS.asf beside) and .bvh files below it (default: the installed "
                 "or source data/)")
      ->type_name("DIR");
  length_unit.add(sub);
  sub.add_option("--shard", shard, "measure shard K of N (K/N, 1-based) of the clips, for `bapbench merge`")
      ->type_name("K/N")
      ->capture_default_str();
  sub.add_flag("--keep-going", keep_going, "skip a file that fails to read (reported) instead of stopping");
  sub.add_option("--clips", clips, "only these clips or motions (comma-separated)")->type_name("LIST");
  sub.add_option("--asf", reading.asf, "one ASF skeleton for every AMC clip (default: each clip's SS.asf)")
      ->type_name("FILE")
      ->check(existing_file("--asf"));
  sub.add_option("--source-fps", reading.source_fps,
                 "capture rate of every AMC clip (AMC stores none; default: clips.csv's, or CMU's 120)")
      ->check(positive());
  sub.add_option("--frames", reading.frames,
                 "keep frames A:B of every clip as read (1-based, inclusive, before any --fps reduction; B past a "
                 "clip's end stops there)")
      ->type_name("A:B")
      ->check(frames_check());
  sub.add_option("--levels", reading.levels, "hierarchy depth → skeleton level: depth | clamp:K | scale:K (default clamp:6)")
      ->type_name("MODE")
      ->check(levels_check());
}

bench::ClipSelection CorpusArgs::select() const {
  const std::filesystem::path dir = data.empty() ? resource_path("data") : std::filesystem::path(data);
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw IoError(dir.string(), "no such folder (--data)");
  bench::ClipSelection sel = bench::select_run_clips(dir, clips, shard, keep_going, length_unit.value());
  bench::apply_reading(sel.corpus.clips, reading);
  bench::apply_reading(sel.clips, reading);
  return sel;
}

void MeterArgs::add(CLI::App& sub) {
  sub.add_option("--meters", meters,
                 "any of perf, rapl, hwmon, battery (comma-separated), or none; hwmon and battery read each decode "
                 "over --energy-window work/idle window pairs")
      ->type_name("LIST")
      ->capture_default_str();
  add_sysfs_root_option(sub, sysfs_root);
  add_energy_window_option(sub, energy_window);
}

void MeterArgs::apply(bench::RunnerOptions& ro) const {
  const auto list = bench::split_list(meters);
  for (const auto& m : list)
    if (m != "perf" && m != "rapl" && m != "hwmon" && m != "battery" && m != "none")
      throw UsageError("--meters takes perf, rapl, hwmon, battery or none, not '" + m + "'");
  auto has = [&](const char* m) { return std::find(list.begin(), list.end(), m) != list.end(); };
  ro.counters = has("perf");
  ro.rapl = has("rapl");
  ro.hwmon = has("hwmon");
  ro.battery = has("battery");
  ro.sysfs_root = sysfs_root;
  ro.energy_window_s = energy_window;
}

void add_sysfs_root_option(CLI::App& sub, std::string& dir) {
  sub.add_option("--sysfs-root", dir,
                 "read hwmon and power_supply under this sysfs folder instead of /sys (a fixture tree standing in "
                 "for a machine)")
      ->type_name("DIR")
      ->check(existing_dir("--sysfs-root"))
      ->capture_default_str();
}

void add_energy_window_option(CLI::App& sub, double& seconds) {
  sub.add_option("--energy-window", seconds,
                 "seconds of each work window and of each idle window the hwmon and battery meters read (two "
                 "interleaved pairs per decode); long enough for the battery reading to move many steps")
      ->type_name("S")
      ->check(positive())
      ->capture_default_str();
}

void ProfileArgs::add(CLI::App& sub) {
  sub.add_option("--wnic-profile", wnic, "WNIC profile (energy/profiles/wnic)")->type_name("NAME|FILE")->capture_default_str();
  sub.add_option("--cpu-profile", cpu,
                 "CPU energy profile NAME|FILE used when RAPL is missing; auto: the profile whose \"match\" fits the "
                 "CPU model, else modeled CPU energy is unavailable")
      ->type_name("NAME|FILE")
      ->capture_default_str();
}

void add_out_option(CLI::App& sub, std::string& out) {
  sub.add_option("-o,--out", out, "results folder")->type_name("DIR")->capture_default_str();
}

void add_progress_option(CLI::App& sub, std::string& mode) {
  sub.add_option("--progress", mode, "progress on stderr: auto (redrawn on a terminal, one line per step "
                                     "elsewhere) | always (one line per step) | never")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->type_name("MODE")
      ->capture_default_str();
}

void add_time_limit_option(CLI::App& sub, double& seconds) {
  sub.add_option("--time-limit", seconds,
                 "after this many seconds start no new work (clip, frontier point, search task), write what is done "
                 "and exit 5; 0: no limit")
      ->check(non_negative())
      ->type_name("SECONDS")
      ->capture_default_str();
}

report::RunOptions options_of(const CLI::App& app) {
  report::RunOptions o;
  for (const CLI::Option* opt : app.get_options()) {
    std::string name = opt->get_single_name();
    if (name.empty() || name == "help") continue;
    const bool flag = opt->get_expected_max() == 0;
    if (flag) {  // passed or not (a "!--no-x" flag's result text is its negation, so the count says it)
      o[name] = {{"value", opt->count() > 0}, {"given", opt->count() > 0}};
      continue;
    }
    std::vector<std::string> given = opt->results();
    if (given.empty()) given.push_back(opt->get_default_str());
    auto typed = [](const std::string& t) -> nlohmann::json {
      if (t == "true" || t == "false") return t == "true";
      char* end = nullptr;
      const double d = std::strtod(t.c_str(), &end);
      if (!t.empty() && end == t.c_str() + t.size() && std::isfinite(d)) return d;
      return t;
    };
    nlohmann::json v = nlohmann::json::array();
    for (const auto& g : given) v.push_back(typed(g));
    o[name] = {{"value", v.size() == 1 ? v[0] : v}, {"given", opt->count() > 0}};
  }
  return o;
}

}  // namespace bap::cli
