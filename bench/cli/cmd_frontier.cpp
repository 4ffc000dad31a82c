// bapbench frontier: every codec over its whole knob range on the chosen clips (bench/runner/frontier.h).
#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <set>

#include "bench/cli/build_info.h"
#include "bench/cli/command.h"
#include "bench/cli/length_unit_arg.h"
#include "bench/cli/run_record.h"
#include "bench/runner/frontier.h"
#include "codecs/common/atomic_file.h"
#include "codecs/common/error.h"
#include "codecs/common/resources.h"
#include "energy/cpu_model.h"
#include "energy/machine.h"
#include "energy/profiles.h"
#include "reports/machine_report.h"

namespace bap::cli {
namespace {
namespace fs = std::filesystem;

struct FrontierArgs {
  std::string data, out = "out/frontier", clips, codecs, meters = "perf,rapl", shard = "1/1";
  double fps = 33, min_time = 0.02;
  int min_reps = 3;
  bool reduced = false, json = false, plots = true, keep_going = false;
  std::string wnic = "paper-eq10", cpu = "auto";
  LengthUnitArg length_unit;
};

void run(const FrontierArgs& a, const report::RunOptions& run_options) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path data = a.data.empty() ? resource_path("data") : fs::path(a.data);
  const fs::path out = a.out;
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw IoError(out.string(), "exists and is not a folder (--out)");
  const bench::ClipSelection sel = select_run_clips(data, a.clips, a.shard, a.keep_going, a.length_unit.value());
  bench::FrontierOptions fo;
  fo.fps = a.fps;
  fo.reduced = a.reduced;
  fo.codecs = split_list(a.codecs);
  for (const auto& c : fo.codecs) (void)find_codec(c);  // unknown names are usage errors, before any work
  fo.wnic = a.wnic == "paper-eq10" ? paper_wnic_profile() : load_wnic_profile(find_energy_profile("wnic", a.wnic));
  const CpuProfileChoice cpu = choose_cpu_profile(probe_machine().model_name, a.cpu, energy_profile_dir() / "cpu");
  fo.cpu = cpu.profile;
  fo.cpu_unavailable = cpu.why_unavailable;
  const bool tty = ::isatty(2);
  if (a.keep_going)
    fo.on_skip = [&](const bench::SkippedFile& s) {
      if (tty) fmt::print(stderr, "\r\033[K");
      print_skipped(s.error);
    };
  const auto meters = split_list(a.meters);
  for (const auto& m : meters)
    if (m != "perf" && m != "rapl" && m != "none") throw UsageError("--meters takes perf, rapl or none, not '" + m + "'");
  bench::RunnerOptions ro;
  ro.counters = std::find(meters.begin(), meters.end(), "perf") != meters.end();
  ro.rapl = std::find(meters.begin(), meters.end(), "rapl") != meters.end();
  ro.min_seconds = a.min_time;
  ro.min_reps = a.min_reps;
  ro.warmup_min = 1;
  ro.max_seconds = std::max(ro.min_seconds, 0.05);
  bench::Runner runner(ro);
  const std::string commit = build_commit();
  nlohmann::json meta = {{"command", command_line()}, {"commit", commit}, {"fps", a.fps}, {"reduced", a.reduced},
                         {"shard", sel.shard.label()}, {"wnic_profile", a.wnic},
                         {"cpu_profile", fo.cpu ? fo.cpu->name : "none: " + fo.cpu_unavailable}, {"rapl", runner.rapl_status()}};
  auto progress = [&](const std::string& clip, const std::string& stage) {
    if (tty) fmt::print(stderr, "\r\033[K{}: {}", clip, stage);
  };
  fs::create_directories(out);
  remove_stale_temporaries(out);
  const bench::FrontierRun r = bench::run_frontier(sel.clips, fo, runner, out, false, commit, meta.dump(), progress);
  if (tty) fmt::print(stderr, "\r\033[K");

  // machine.json as `tables` writes it, so `bapbench merge` joins frontier shards the same way.
  report::BuildInfo build{BAPBENCH_VERSION, BAPBENCH_COMPILER, BAPBENCH_CXX_FLAGS, BAPBENCH_SOURCE_DIR, commit};
  build.openmp_threads = omp_get_max_threads();
  nlohmann::json mj = report::machine_json(build, run_options);
  const MeterRecord meters_used = meter_record(runner, ro.counters);
  mj["meters"] = meters_used.json;
  mj["models"] = {{"wnic", report::profile_record(find_energy_profile("wnic", a.wnic))}, {"cpu", cpu_model_record(cpu)}};
  mj["models"]["wnic"]["name"] = fo.wnic.name;
  mj["options"].update(nlohmann::json{{"min_time_s", a.min_time}, {"min_reps", a.min_reps}, {"max_time_s", ro.max_seconds},
                                      {"warmup_min", ro.warmup_min}, {"encode_reps", fo.encode_reps},
                                      {"decode_cpu_time_meter", runner.cpu_time_meter()},
                                      {"codecs", a.codecs.empty() ? "all" : a.codecs}});
  std::vector<bench::SkippedFile> skipped = sel.corpus.skipped;
  std::set<std::string> failed, skipped_paths;
  for (const auto& s : r.skipped) {
    skipped.push_back(s);
    skipped_paths.insert(s.path);
  }
  std::vector<std::string> measured;  // the clips that read, for the pictures
  for (const auto& c : sel.clips) {
    if (skipped_paths.count(c.path)) failed.insert(c.clip);
    else measured.push_back(c.clip);
  }
  mj.update(selection_record(sel, failed, skipped, a.keep_going));
  mj["folders"] = nlohmann::json::array();  // a frontier folder has no frame-rate subfolders
  mj["command"] = command_line();
  mj["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_file_atomic(out / "machine.json", mj.dump(2) + "\n");  // marks the folder complete

  std::vector<std::string> pictures;
  if (a.plots) try {
      pictures = report::plot_frontier(out, measured, commit);
    } catch (const IoError& e) {
      throw IoError(out.string(), std::string("plots missing: ") + e.what() +
                                      "; frontier.csv, frontier.json and machine.json are written");
    }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.json) {
    std::ifstream in(out / "frontier.json");
    fmt::print("{}", std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()));
    return;
  }
  std::set<std::string> codecs, front;
  for (const auto& p : r.points) {
    codecs.insert(p.codec);
    if (p.pareto_max) front.insert(p.clip + ": " + p.codec);
  }
  fmt::print("wrote {}/frontier.csv, frontier.json, frontier_equal_error.csv, machine.json ({} points, {} codecs, {} clips{}{}) in {:.1f} s\n",
             a.out, r.points.size(), codecs.size(), measured.size(),
             sel.shard.n > 1 ? fmt::format(" of {}, shard {}", sel.corpus.clips.size(), sel.shard.label()) : "",
             pictures.empty() ? "" : fmt::format(", {} pictures", pictures.size()), elapsed);
  if (!skipped.empty())
    fmt::print("  skipped {} files that failed to read (--keep-going; listed in machine.json)\n", skipped.size());
  std::string f;
  for (const auto& s : front) f += (f.empty() ? "" : ", ") + s;
  fmt::print("  Pareto set (max error): {}\n", f.empty() ? "(no points)" : f);
}

const Registration reg(
    "frontier", "every codec over its knob grid: bytes, DEF/max/p99/RMS error, decode cost and energies, Pareto sets",
    [](CLI::App& sub) {
      auto a = std::make_shared<FrontierArgs>();
      sub.add_option("--data", a->data,
                     "folder with clips.csv, or with .amc (SS.asf beside) and .bvh files below it (default: the installed or source data/)")
          ->type_name("DIR");
      sub.add_option("--shard", a->shard, "measure shard K of N (K/N, 1-based) of the clips, for `bapbench merge`")
          ->capture_default_str();
      sub.add_flag("--keep-going", a->keep_going, "skip a file that fails to read (reported) instead of stopping");
      sub.add_option("--clips", a->clips, "only these clips or motions (comma-separated)");
      a->length_unit.add(sub);
      sub.add_option("--codecs", a->codecs, "only these codecs (comma-separated; default: all)");
      sub.add_option("--out", a->out, "results folder")->capture_default_str();
      sub.add_option("--fps", a->fps, "frame rate to resample to; 0 = the clip's own")->capture_default_str();
      sub.add_flag("--reduced", a->reduced, "the coarser grid the main job runs");
      sub.add_flag("--json", a->json, "print frontier.json on stdout");
      sub.add_flag("!--no-plots", a->plots, "skip the pictures (scripts/plot-frontier, gnuplot)");
      sub.add_option("--meters", a->meters, "perf,rapl | perf | rapl | none")->capture_default_str();
      sub.add_option("--min-time", a->min_time, "seconds of timed decode repetitions per point")->capture_default_str();
      sub.add_option("--min-reps", a->min_reps, "minimum timed decode repetitions per point")->capture_default_str();
      sub.add_option("--wnic-profile", a->wnic, "WNIC profile (energy/profiles/wnic)")->capture_default_str();
      sub.add_option("--cpu-profile", a->cpu, "CPU energy profile used when RAPL is missing (auto: matched to this CPU)")->capture_default_str();
      sub.callback([a, &sub] { run(*a, options_of(sub)); });
    },
    55);

}  // namespace
}  // namespace bap::cli
