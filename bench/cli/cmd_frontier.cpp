// bapbench frontier: every codec over its whole knob range on the chosen clips (bench/runner/frontier.h).
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>

#include "bench/cli/build_info.h"
#include "bench/cli/command.h"
#include "bench/cli/run_args.h"
#include "bench/runner/progress.h"
#include "bench/runner/run_record.h"
#include "bench/runner/time_limit.h"
#include "bench/runner/frontier.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "base/resources.h"
#include "energy/cpu_model.h"
#include "energy/machine.h"
#include "energy/profiles.h"
#include "reports/csv.h"
#include "reports/machine_report.h"
#include "reports/run_manifest.h"

namespace bap::cli {
namespace {
namespace fs = std::filesystem;

struct FrontierArgs {
  CorpusArgs corpus;
  MeterArgs meters;
  ProfileArgs profiles;
  std::string out = "out/frontier", codecs;
  std::string fps = "33";  // "33", "native", "33,native", ...
  double min_time = 0.02;
  double max_time = 0.05;  // cap on a point's timed decode repetitions (and its warm-up), seconds
  int min_reps = 3;
  bool reduced = false, json = false, plots = true;
  double time_limit = 0;  // seconds; 0: none
  std::string progress = "auto";
};

// --fps: rates to resample to, comma-separated; "native" (or 0) is the clip's own.
std::vector<double> parse_rates(const std::string& text) {
  std::vector<double> out;
  for (const std::string& item : bench::split_list(text)) {
    if (item == "native") {
      out.push_back(0);
      continue;
    }
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v) || v < 0)
      throw UsageError("--fps takes rates ≥ 0 or 'native', comma-separated, not '" + item + "'");
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  if (out.empty()) throw UsageError("--fps names no rate");
  return out;
}

void run(const FrontierArgs& a, const report::RunOptions& run_options) {
  const auto t0 = std::chrono::steady_clock::now();
  const bench::TimeLimit limit(a.time_limit);
  const fs::path out = a.out;
  // Every option before the clips are read, and the output folder before anything is made.
  bench::FrontierOptions fo;
  fo.rates = parse_rates(a.fps);
  fo.fps = fo.rates.front();
  fo.reduced = a.reduced;
  fo.codecs = bench::parse_codec_list(a.codecs, "--codecs");
  check_output_folder(out, "--out");
  const bench::ClipSelection sel = a.corpus.select();
  const std::string& wnic = a.profiles.wnic;
  fo.wnic = wnic == "paper-eq10" ? paper_wnic_profile() : load_wnic_profile(find_energy_profile("wnic", wnic));
  const CpuProfileChoice cpu = choose_cpu_profile(read_machine_info().model_name, a.profiles.cpu, energy_profile_dir() / "cpu");
  fo.cpu = cpu.profile;
  fo.cpu_unavailable = cpu.why_unavailable;
  if (a.corpus.keep_going)
    fo.on_skip = [&](const bench::SkippedFile& s) { bench::print_skipped(s.error); };
  fo.stop = limit.predicate();
  fo.keep_points = a.json;  // else each clip's points are written and dropped: memory flat over a corpus
  bench::RunnerOptions ro;
  a.meters.apply(ro);
  ro.min_seconds = a.min_time;
  ro.min_reps = a.min_reps;
  ro.warmup_min = 1;
  ro.max_seconds = std::max(ro.min_seconds, a.max_time);
  ro.warmup_max_seconds = std::min(ro.warmup_max_seconds, std::max(a.max_time, ro.min_seconds));
  bench::Runner runner(ro);
  const std::string commit = build_commit();
  nlohmann::json meta = {{"command", command_line()}, {"commit", commit}, {"fps", fo.rates.size() == 1 ? nlohmann::json(fo.fps) : nlohmann::json(fo.rates)}, {"reduced", a.reduced},
                         {"shard", sel.shard.label()}, {"wnic_profile", wnic},
                         {"cpu_profile", fo.cpu ? fo.cpu->name : "none: " + fo.cpu_unavailable}, {"rapl", runner.rapl_status()},
                         {"hwmon", runner.hwmon_status()}, {"battery", runner.battery_status()},
                         {"time_limit_s", a.time_limit}};
  // One unit per grid point: the ETA follows the points, which cost alike within a clip.
  std::size_t points = 0;
  if (fo.codecs.empty())
    for (const auto& e : codec_registry()) points += e.frontier_grid(fo.reduced).size();
  for (const auto& c : fo.codecs) points += c.grid(fo.reduced).size();
  bench::Progress progress(points * sel.clips.size() * fo.rates.size(), a.progress);
  bool started = false;
  fs::create_directories(out);
  remove_stale_temporaries(out);
  const bench::FrontierRun r = bench::run_frontier(sel.clips, fo, runner, out, meta.dump(),
                                                   [&](const std::string& clip, const std::string& stage) {
                                                     if (started) progress.unit_done();
                                                     started = true;
                                                     progress.step(clip, stage);
                                                   });
  progress.finish();

  // machine.json as `tables` writes it, so `bapbench merge` joins frontier shards the same way.
  report::BuildInfo build = build_info();
  build.openmp_threads = omp_get_max_threads();
  nlohmann::json mj = report::machine_json(build, run_options);
  const bench::MeterRecord meters_used = bench::meter_record(runner, ro.counters);
  mj["meters"] = meters_used.json;
  mj["models"] = {{"wnic", report::profile_record(find_energy_profile("wnic", wnic))}, {"cpu", bench::cpu_model_record(cpu)}};
  mj["models"]["wnic"]["name"] = fo.wnic.name;
  mj["options"].update(nlohmann::json{{"min_time_s", a.min_time}, {"min_reps", a.min_reps}, {"max_time_s", ro.max_seconds},
                                      {"warmup_min", ro.warmup_min}, {"encode_reps", fo.encode_reps},
                                      {"decode_cpu_time_meter", runner.cpu_time_meter()},
                                      {"codecs", a.codecs.empty() ? "all" : a.codecs}});
  std::vector<bench::SkippedFile> skipped_files = sel.corpus.skipped;
  std::set<std::string> failed, skipped_paths;
  for (const auto& s : r.skipped) {
    skipped_files.push_back(s);
    skipped_paths.insert(s.path);
  }
  std::vector<std::string> measured;  // the clips that read
  for (const auto& c : sel.clips) {
    if (skipped_paths.count(c.path)) failed.insert(c.clip);
    else measured.push_back(c.clip);
  }
  mj.update(bench::selection_record(sel, failed, skipped_files, a.corpus.keep_going));
  const std::size_t skipped = r.skipped_clips.size() + r.skipped_points.size();
  if (skipped)  // merge refuses a shard cut short
    mj["time_limit"] = {{"seconds", a.time_limit}, {"cut_short", true},
                        {"skipped", [&] {
                           nlohmann::json k = r.skipped_clips;
                           for (const auto& p : r.skipped_points) k.push_back(p);
                           return k;
                         }()}};
  mj["folders"] = nlohmann::json::array();  // a frontier folder has no frame-rate subfolders
  mj["command"] = command_line();
  mj["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report::write_manifest(out, report::RunManifest::from_json(mj, (out / "machine.json").string()));  // marks the folder complete

  // The pictures after the CSV/JSON: a failed plot costs only the pictures.
  bench::FrontierPictures pics;
  if (a.plots) pics = bench::plot_frontier(out, r.clips_written, commit);
  auto finish = [&] {
    if (!pics.failure.empty())
      throw IoError(a.out, "pictures missing: " + pics.failure + "; frontier.csv, frontier.json and machine.json are written");
    if (skipped) {
      std::string what;
      for (const auto& c : r.skipped_clips) what += (what.empty() ? "" : ", ") + c;
      fmt::print(stderr, "bapbench: {}: cut short by --time-limit {:g} s: {} clips and {} points skipped{}{}\n", a.out,
                 a.time_limit, r.skipped_clips.size(), r.skipped_points.size(),
                 what.empty() ? "" : " (clips: ", what.empty() ? "" : what + ")");
      set_exit_code(kExitTimeLimit);
    }
  };
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.json) {
    std::ifstream in(out / "frontier.json");
    fmt::print("{}", std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()));
    finish();
    return;
  }
  const std::set<std::string>& codecs = r.codecs;
  const std::set<std::string>& front = r.pareto_max;
  fmt::print("wrote {}/frontier.csv, frontier.json, frontier_equal_error.csv, machine.json ({} points, {} codecs, {} clips{}{}) in {:.1f} s\n",
             a.out, r.point_count, codecs.size(), measured.size(),
             sel.shard.n > 1 ? fmt::format(" of {}, shard {}", sel.corpus.clips.size(), sel.shard.label()) : "",
             pics.pictures.empty() ? "" : fmt::format(", {} pictures", pics.pictures.size()), elapsed);
  if (!skipped_files.empty())
    fmt::print("  skipped {} files that failed to read (--keep-going; listed in machine.json)\n", skipped_files.size());
  std::string f;
  for (const auto& s : front) f += (f.empty() ? "" : ", ") + s;
  fmt::print("  Pareto set (max error): {}\n", f.empty() ? "(no points)" : f);
  finish();
}

const Registration reg(
    "frontier", "every codec over its knob grid: bytes, DEF/max/p99/RMS error, decode cost and energies, Pareto sets",
    [](CLI::App& sub) {
      auto a = std::make_shared<FrontierArgs>();
      a->corpus.add(sub);
      sub.add_option("--codecs", a->codecs,
                     "only these codecs (comma-separated; default: all), each with settings in place of its sweep: "
                     "quant-zstd:level=1,3,19, bounded-pack:max-error=0.1,1:block=8,16")
          ->type_name("LIST");
      add_out_option(sub, a->out);
      sub.add_option("--fps", a->fps,
                     "frame rates to resample to, comma-separated; native (or 0) = the clip's own, e.g. 33,native")
          ->type_name("LIST")
          ->capture_default_str();
      sub.add_flag("--reduced", a->reduced, "the coarser grid the main job runs");
      sub.add_flag("--json", a->json, "print frontier.json on stdout");
      sub.add_flag("!--no-plots", a->plots, "skip the pictures (scripts/plot-frontier, gnuplot)");
      a->meters.add(sub);
      sub.add_option("--min-time", a->min_time, "seconds of timed decode repetitions per point")
          ->check(non_negative())
          ->capture_default_str();
      sub.add_option("--max-time", a->max_time,
                     "at most these seconds of timed decode (and of warm-up) repetitions per point, once --min-reps "
                     "are done; corpus runs lower it")
          ->check(non_negative())
          ->capture_default_str();
      sub.add_option("--min-reps", a->min_reps, "minimum timed decode repetitions per point")
          ->check(positive())
          ->capture_default_str();
      a->profiles.add(sub);
      add_time_limit_option(sub, a->time_limit);
      add_progress_option(sub, a->progress);
      sub.callback([a, &sub] { run(*a, options_of(sub)); });
    },
    55);

}  // namespace
}  // namespace bap::cli
