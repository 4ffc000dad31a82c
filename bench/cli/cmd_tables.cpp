// bapbench tables: Tables 1–3 and the Fig. 4–6 data, at the paper's 33 fps and the native rate.
#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include "bench/cli/build_info.h"
#include "bench/cli/command.h"
#include "bench/cli/length_unit_arg.h"
#include "bench/cli/progress.h"
#include "bench/cli/run_record.h"
#include "bench/cli/time_limit.h"
#include "bench/runner/frontier.h"
#include "bench/runner/corpus.h"
#include "bench/runner/study.h"
#include "codecs/bapindex/bapindex.h"
#include "codecs/common/atomic_file.h"
#include "codecs/common/checksum.h"
#include "codecs/common/error.h"
#include "codecs/common/resources.h"
#include "codecs/common/spawn.h"
#include "energy/clock.h"
#include "energy/counters.h"
#include "energy/cpu_model.h"
#include "energy/machine.h"
#include "energy/profiles.h"
#include "reports/machine_report.h"
#include "reports/summary.h"
#include "reports/tables.h"

namespace bap::cli {
namespace {
namespace fs = std::filesystem;

struct TablesArgs {
  std::string data, out = "out/tables";
  double fps = 33;
  bool native = true;
  std::string meters = "perf,rapl";
  std::string events;
  int nd_step = 0, max_nd_values = 24, nd_min = 30, search_reps = 1;
  double min_time = 0.05, max_time = 0.5, target_ci = 1.0;
  int min_reps = 6, pin_cpu = -1, decode_rounds = 3;
  bool closed_loop = true, plots = false, force = false, json = false, frontier = true, keep_going = false;
  std::string clips, codecs, shard = "1/1";
  std::string decoder = "auto";  // BAP-Indexing decoder loop of the timed decodes
  std::string progress = "auto";
  int threads = 0;  // 0: OpenMP's default (every core)
  double time_limit = 0;  // seconds; 0: none
  std::string wnic = "paper-eq10", cpu = "auto", bus = "horowitz-2014-dram";
  LengthUnitArg length_unit;
};

fs::path default_data_dir() { return resource_path("data"); }

void run_tables(const TablesArgs& a, const std::string& command_line, const report::RunOptions& run_options) {
  const auto t_start = std::chrono::steady_clock::now();
  const TimeLimit limit(a.time_limit);
  std::vector<std::string> cut_short;  // what --time-limit skipped, "fps33 02_03" or "fps33/frontier ..."
  const fs::path data = a.data.empty() ? default_data_dir() : fs::path(a.data);
  const fs::path out = a.out;
  std::error_code ec;
  if (!fs::is_directory(data, ec)) throw IoError(data.string(), "no such folder (--data)");
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw IoError(out.string(), "exists and is not a folder (--out)");
  if (a.min_reps == 0 && a.min_time == 0)
    throw UsageError("--min-reps 0 with --min-time 0 times nothing; give one of them a positive value");
  const bench::ClipSelection selection = select_run_clips(data, a.clips, a.shard, a.keep_going, a.length_unit.value());
  const bench::Shard& shard = selection.shard;
  const bench::Corpus& corpus = selection.corpus;
  const std::vector<bench::ClipSpec>& specs = selection.clips;
  std::vector<bench::SkippedFile> skipped = corpus.skipped;
  std::set<std::string> failed;  // clips that failed to parse (--keep-going), skipped at every rate
  const std::string commit = build_commit();
  const std::string previous = report::results_commit(out);
  if (!previous.empty() && previous != commit && !a.force)
    throw UsageError(fmt::format("{} holds results of commit {}, this is {}; use another --out or pass --force",
                                 out.string(), previous, commit));
  fs::create_directories(out);
  remove_stale_temporaries(out);

  // Meters
  std::set<std::string> meters;
  for (auto& m : split_list(a.meters)) meters.insert(m);
  for (const auto& m : meters)
    if (m != "perf" && m != "rapl" && m != "none") throw UsageError("--meters takes perf, rapl or none, not '" + m + "'");
  bench::RunnerOptions ro;
  ro.counters = meters.count("perf") > 0;
  if (!a.events.empty()) ro.events = split_list(a.events);
  ro.rapl = meters.count("rapl") > 0;
  ro.min_seconds = a.min_time;
  ro.min_reps = a.min_reps;
  if (ro.counters && !a.events.empty()) {
    // A name libpfm4 does not know is a typo, not a machine without that counter.
    CounterGroup probe(ro.events);
    for (const auto& e : probe.events())
      if (e.drop == CounterDrop::unknown_name) throw UsageError("--events: unknown event '" + e.name + "': " + e.reason);
  }
  if (a.threads > 0) omp_set_num_threads(a.threads);
  ro.max_seconds = std::max(a.max_time, a.min_time);
  ro.target_ci = a.target_ci / 100.0;
  ro.pin_cpu = a.pin_cpu;
  bench::Runner runner(ro);

  bench::StudyOptions so;
  so.nd_min = a.nd_min;
  so.nd_step = a.nd_step;
  so.max_nd_values = a.max_nd_values;
  so.search_reps = a.search_reps;
  so.closed_loop = a.closed_loop;
  so.codecs = split_list(a.codecs);
  so.bapindex_decoder = bapindex::decoder_path_name(bapindex::resolve_decoder_path(bapindex::parse_decoder_path(a.decoder)));
  so.wnic = a.wnic == "paper-eq10" ? paper_wnic_profile() : load_wnic_profile(find_energy_profile("wnic", a.wnic));
  const MachineInfo host = probe_machine();
  CpuProfileChoice cpu_choice = choose_cpu_profile(host.model_name, a.cpu, energy_profile_dir() / "cpu");
  so.cpu = cpu_choice.profile;
  so.cpu_unavailable = cpu_choice.why_unavailable;
  so.bus = load_bus_profile(find_energy_profile("bus", a.bus));

  struct RunSpec { std::string folder, title; double fps; };
  std::vector<RunSpec> runs;
  if (a.fps > 0) runs.push_back({fmt::format("fps{}", report::format_number(a.fps, 3)),
                                 fmt::format("{} fps (the paper's setting)", report::format_number(a.fps, 3)), a.fps});
  if (a.native) runs.push_back({"native", "native rate (120 fps CMU capture)", 0});
  if (runs.empty()) throw UsageError("nothing to run: --fps 0 with --no-native");

  Progress progress(runs.size() * specs.size(), a.progress);
  std::vector<report::SummaryRun> summary;
  for (const auto& r : runs) {
    report::SummaryRun sr;
    sr.folder = r.folder;
    sr.title = r.title;
    so.fps = r.fps;
    // Clips are prepared in batches; each batch's decodes are then timed in rounds across its clips.
    constexpr std::size_t kBatch = 8;
    std::vector<bench::PreparedClip> batch;
    auto step = [&](const std::string& clip, const std::string& st) { progress.step(r.folder + " " + clip, st); };
    auto time_batch = [&] {
      bench::measure_decode_rounds(batch, so, runner, a.decode_rounds, step);
      for (auto& p : batch) sr.clips.push_back(std::move(p.study));
      batch.clear();
    };
    for (const auto& spec : specs) {
      if (failed.count(spec.clip)) continue;
      if (limit.passed()) {
        cut_short.push_back(r.folder + " " + spec.clip);
        progress.unit_done();
        continue;
      }
      try {
        batch.push_back(bench::prepare_clip(spec, so, step));
      } catch (const InputError& e) {
        if (!a.keep_going) throw;
        progress.finish();
        print_skipped(e.what());
        skipped.push_back({spec.path, e.what()});
        failed.insert(spec.clip);
      }
      progress.unit_done();
      if (batch.size() == kBatch) time_batch();
    }
    if (!batch.empty()) time_batch();
    fs::create_directories(out / r.folder);
    remove_stale_temporaries(out / r.folder);
    report::write_tables(out / r.folder, sr.clips);
    summary.push_back(std::move(sr));
  }
  progress.finish();

  // The reduced frontier (bench/runner/frontier.h) at the first rate, with its own short timings.
  std::string frontier_md;
  std::optional<bench::FrontierRun> frontier;
  const std::string frontier_folder = runs.front().folder + "/frontier";
  double frontier_s = 0;
  if (a.frontier && limit.passed()) {
    cut_short.push_back(frontier_folder + " (the whole reduced frontier)");
  } else if (a.frontier) {
    const auto tf = std::chrono::steady_clock::now();
    bench::FrontierOptions fo;
    fo.fps = runs.front().fps;
    fo.reduced = true;
    fo.encode_reps = 2;
    fo.wnic = so.wnic;
    fo.cpu = so.cpu;
    fo.cpu_unavailable = so.cpu_unavailable;
    fo.stop = limit.predicate();
    bench::RunnerOptions fro = ro;
    fro.min_seconds = std::min(a.min_time, 0.01);
    fro.min_reps = 3;
    fro.warmup_min = 1;
    fro.max_seconds = 0.02;
    bench::Runner frunner(fro);
    const std::string& folder = frontier_folder;
    nlohmann::json meta = {{"command", command_line}, {"commit", commit}, {"fps", fo.fps}, {"reduced", true}};
    std::vector<bench::ClipSpec> fspecs;  // the clips that read (--keep-going skips the others)
    for (const auto& sp : specs)
      if (!failed.count(sp.clip)) fspecs.push_back(sp);
    frontier = bench::run_frontier(fspecs, fo, frunner, out / folder, meta.dump(),
                                   [&](const std::string& clip, const std::string& st) {
                                     progress.step(folder + " " + clip, st);
                                   });
    progress.finish();
    for (const auto& c : frontier->skipped_clips) cut_short.push_back(folder + " " + c + " (every point)");
    for (const auto& p : frontier->skipped_points) cut_short.push_back(folder + " " + p);
    frontier_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count();
  }
  // The frontier's section of summary.md, with the pictures drawn so far (none before plotting).
  auto frontier_section = [&](const std::vector<std::string>& pictures) {
    if (!frontier) return;
    std::vector<std::string> pics;
    for (const auto& p : pictures) pics.push_back(frontier_folder + "/" + p);
    frontier_md = report::frontier_markdown(frontier->points, frontier->table, pics,
                                            fmt::format("Frontier (reduced grid, {}; `{}/frontier.csv`; {:.1f} s)",
                                                        runs.front().title, frontier_folder, frontier_s));
  };
  frontier_section({});

  // machine.json
  report::BuildInfo build{BAPBENCH_VERSION, BAPBENCH_COMPILER, BAPBENCH_CXX_FLAGS, BAPBENCH_SOURCE_DIR, commit};
  build.openmp_threads = omp_get_max_threads();
  nlohmann::json mj = report::machine_json(build, run_options);
  MeterRecord meters_used = meter_record(runner, ro.counters);
  std::vector<std::string> meter_lines = meters_used.lines;
  meter_lines.push_back(fmt::format("BAP-Indexing decoder loop: {} (--decoder {})", so.bapindex_decoder, a.decoder));
  mj["meters"] = meters_used.json;
  const nlohmann::json cpu_model = cpu_model_record(cpu_choice);
  mj["models"] = {{"wnic", report::profile_record(find_energy_profile("wnic", a.wnic))},
                  {"cpu", cpu_model},
                  {"bus", report::profile_record(find_energy_profile("bus", a.bus))}};
  mj["models"]["wnic"]["name"] = so.wnic.name;
  mj["models"]["bus"]["name"] = so.bus.name;
  // What the run resolved, beside the command line's options that machine_json recorded.
  mj["options"].update(nlohmann::json{{"fps", a.fps}, {"native", a.native}, {"nd_min", a.nd_min}, {"nd_step", a.nd_step},
                   {"max_nd_values", a.max_nd_values}, {"closed_loop", a.closed_loop}, {"meters", a.meters},
                   {"min_time_s", a.min_time}, {"min_reps", a.min_reps}, {"max_time_s", ro.max_seconds},
                   {"decode_rounds", a.decode_rounds},
                   {"target_ci_pct", a.target_ci}, {"pin_cpu", a.pin_cpu}, {"decode_cpu_time_meter", runner.cpu_time_meter()},
                   {"threads", omp_get_max_threads()}, {"codecs", a.codecs.empty() ? "all" : a.codecs},
                   {"bapindex_decoder", so.bapindex_decoder}});
  mj.update(selection_record(selection, failed, skipped, a.keep_going));
  mj["folders"] = nlohmann::json::array();
  for (const auto& r : runs) mj["folders"].push_back(r.folder);
  mj["command"] = command_line;
  mj["time_limit"] = {{"seconds", a.time_limit}, {"cut_short", !cut_short.empty()}, {"skipped", cut_short}};

  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  mj["elapsed_s"] = elapsed;
  const auto& machine = mj["machine"]["cpu"];
  std::string machine_line = fmt::format("{} ({} logical CPUs), commit {}", machine.value("model_name", std::string("?")),
                                         machine.value("logical_cpus", 0), commit.substr(0, 12));
  auto write_summary = [&](const std::string& plots_note) {
    std::string md = report::summary_markdown(summary, meter_lines, command_line, machine_line, elapsed, plots_note);
    if (shard.n > 1)
      md += fmt::format("\n## Shard\n\nShard {} of the {} clips of {} ({} here); `bapbench merge` joins the shards.\n",
                        shard.label(), corpus.clips.size(), data.string(), specs.size() - failed.size());
    if (!skipped.empty()) {
      md += "\n## Skipped files (--keep-going)\n\n";
      for (const auto& sk : skipped) md += "- `" + sk.error + "`\n";
    }
    if (!cut_short.empty()) {
      md += fmt::format("\n## Cut short (--time-limit {:g} s)\n\nThe run passed its time limit and started no new work "
                        "after it; the tables hold the clips measured before. Skipped ({}):\n\n",
                        a.time_limit, cut_short.size());
      for (const auto& c : cut_short) md += "- " + c + "\n";
    }
    write_file_atomic(out / "summary.md", md + frontier_md);
  };
  // summary.md and machine.json first: a plotting failure never costs the results.
  write_summary(a.plots ? "The pictures are being drawn (scripts/plot); if this line stays, plotting was interrupted." : "");
  write_file_atomic(out / "machine.json", mj.dump(2) + "\n");  // marks the folder complete

  std::string plot_failure;
  if (a.plots) {
    const std::string plot = resource_path("scripts/plot").string();
    for (auto& sr : summary) {
      std::string clip_map;
      for (const auto& c : sr.clips) clip_map += (clip_map.empty() ? "" : ",") + c.motion + "=" + c.clip;
      SpawnOptions so_plot;
      so_plot.out = SpawnOptions::Stream::to_stderr;
      const SpawnResult pr = spawn({plot, (out / sr.folder).string(), "--commit", commit.substr(0, 12), "--rate", sr.title,
                                    "--clips", clip_map},
                                   so_plot);
      if (!pr.ok()) {
        plot_failure = !pr.error.empty() ? pr.error
                                         : fmt::format("{} exited with status {} on {}/", plot, pr.exit_code, sr.folder);
        break;
      }
      for (const auto& c : sr.clips)
        for (const char* fig : {"fig4", "fig4_level", "fig6", "fig5"}) {
          const std::string f = fig;
          std::string rel = f == "fig4_level" ? sr.folder + "/fig4_" + c.motion + "_level.png"
                                              : sr.folder + "/" + f + "_" + c.motion + ".png";
          if (fs::exists(out / rel)) sr.pictures.push_back(rel);
        }
    }
    if (plot_failure.empty() && frontier) {  // the frontier's pictures, after its CSV and summary.md
      const bench::FrontierPictures fp = bench::plot_frontier(out / frontier_folder, frontier->points, commit);
      if (!fp.failure.empty()) plot_failure = fp.failure + " on " + frontier_folder + "/";
      else frontier_section(fp.pictures);
    }
    if (!plot_failure.empty()) {
      for (auto& sr : summary) sr.pictures.clear();
      frontier_section({});
      write_summary("The pictures are missing: " + plot_failure +
                    " (scripts/plot needs gnuplot; scripts/setup installs gnuplot-nox). Every table and CSV is complete.");
    } else {
      write_summary("");
    }
  }
  if (a.json) {
    nlohmann::json j = {{"out", out.string()}, {"folders", mj["folders"]}, {"clips", specs.size()},
                        {"elapsed_s", elapsed}, {"git_commit", commit}, {"meters", meter_lines},
                        {"plots", !a.plots ? nlohmann::json("not requested")
                                           : plot_failure.empty() ? nlohmann::json("drawn")
                                                                  : nlohmann::json("missing: " + plot_failure)},
                        {"cut_short", !cut_short.empty()}, {"skipped_by_time_limit", cut_short}};
    fmt::print("{}\n", j.dump(2));
  } else {
  fmt::print("wrote {} (", out.string());
  for (std::size_t i = 0; i < runs.size(); ++i) fmt::print("{}{}/", i ? ", " : "", runs[i].folder);
  fmt::print(", summary.md, machine.json) for {} clips{} in {:.1f} s\n", specs.size() - failed.size(),
             shard.n > 1 ? " (shard " + shard.label() + ")" : std::string(), elapsed);
  if (!skipped.empty())
    fmt::print("  skipped {} files that failed to read (--keep-going; listed in summary.md and machine.json)\n",
               skipped.size());
  for (const auto& l : meter_lines) fmt::print("  {}\n", l);
  }
  if (!plot_failure.empty())
    throw IoError(out.string(), "plots missing: " + plot_failure + "; summary.md, machine.json and the CSVs are written");
  if (!cut_short.empty()) {
    fmt::print(stderr, "bapbench: {}: cut short by --time-limit {:g} s: {} skipped (listed in summary.md)\n", out.string(),
               a.time_limit, cut_short.size());
    set_exit_code(kExitTimeLimit);
  }
}

const Registration reg(
    "tables", "reproduce Tables 1–3 and the Fig. 4–6 data on the default clips (33 fps and native)",
    [](CLI::App& sub) {
      auto a = std::make_shared<TablesArgs>();
      sub.add_option("--data", a->data,
                     "folder with clips.csv, or with .amc (SS.asf beside) and .bvh files below it (default: the installed or source data/)")
          ->type_name("DIR");
      a->length_unit.add(sub);
      sub.add_option("--shard", a->shard, "measure shard K of N (K/N, 1-based) of the clips, for `bapbench merge`")
          ->type_name("K/N")
          ->capture_default_str();
      sub.add_flag("--keep-going", a->keep_going, "skip a file that fails to read (reported) instead of stopping");
      sub.add_option("-o,--out", a->out, "results folder")->type_name("DIR")->capture_default_str();
      sub.add_option("--fps", a->fps, "the paper's reduced rate; 0 skips it")->check(non_negative())->capture_default_str();
      sub.add_flag("!--no-native", a->native, "skip the native-rate run");
      sub.add_option("--meters", a->meters, "perf,rapl | perf | rapl | none")->type_name("LIST")->capture_default_str();
      sub.add_option("--events", a->events, "perf events (default: cycles,instructions,cache-misses,branch-misses,...); "
                                            "an unknown name is a usage error")->type_name("LIST");
      sub.add_option("--nd-min", a->nd_min, "smallest nd searched")->check(positive())->capture_default_str();
      sub.add_option("--nd-step", a->nd_step, "nd step of the grid; 0 = auto (≤ --max-nd-values values)")
          ->check(non_negative())->capture_default_str();
      sub.add_option("--max-nd-values", a->max_nd_values, "auto nd step: at most this many nd values")
          ->check(positive())->capture_default_str();
      sub.add_option("--search-reps", a->search_reps, "repetitions of the timed QCP search")->check(positive())->capture_default_str();
      sub.add_option("--min-time", a->min_time, "seconds of timed decode repetitions per measurement")
          ->check(non_negative())->capture_default_str();
      sub.add_option("--min-reps", a->min_reps, "minimum timed repetitions (with --min-time, not both 0)")
          ->check(non_negative())->capture_default_str();
      sub.add_option("--max-time", a->max_time,
                     "per-measurement cap (seconds of timed repetitions) when the median's CI stays wider than --target-ci")
          ->capture_default_str();
      sub.add_option("--target-ci", a->target_ci,
                     "stop repeating once the median's 95 % confidence half-width is within this % of the median")
          ->capture_default_str();
      sub.add_option("--decode-rounds", a->decode_rounds,
                     "time each batch of up to 8 clips' decodes in this many rounds (clip 1, 2, ..., then again), "
                     "sharing --min-reps, --min-time and --max-time, and pool the samples")
          ->check(positive())->capture_default_str();
      sub.add_option("--pin-cpu", a->pin_cpu, "CPU the timed thread runs on (-1: the one it is on, -2: do not pin)")
          ->capture_default_str();
      sub.add_flag("!--no-closed-loop", a->closed_loop, "skip the closed-loop columns of Table 2");
      sub.add_flag("--plots", a->plots, "render PNG/SVG with scripts/plot (gnuplot)");
      sub.add_flag("!--no-frontier", a->frontier, "skip the reduced frontier (bapbench frontier --reduced)");
      sub.add_flag("--force", a->force, "write into a folder that holds another commit's results");
      sub.add_option("--clips", a->clips, "only these clips or motions (comma-separated)")->type_name("LIST");
      sub.add_option("--codecs", a->codecs, "time the decode of only these codecs or streams (bapindex, mpeg4, mpeg4-fast, "
                                            "bai8, bai_packed, bai_closed, bounded-rans; comma-separated; default all)")->type_name("LIST");
      sub.add_option("--decoder", a->decoder,
                     "BAP-Indexing decoder loop of the timed decodes: scalar | avx2 | avx512 | auto (the widest this "
                     "CPU runs); in machine.json and summary.md")
          ->capture_default_str();
      sub.add_option("--threads", a->threads, "OpenMP threads of the QCP searches (0: every core); in machine.json")
          ->check(non_negative())->capture_default_str();
      add_progress_option(sub, a->progress);
      add_time_limit_option(sub, a->time_limit);
      sub.add_flag("--json", a->json, "print what was written (folders, clips, meters, plots) as JSON on stdout");
      sub.add_option("--wnic-profile", a->wnic, "WNIC profile (energy/profiles/wnic)")->type_name("NAME|FILE")->capture_default_str();
      sub.add_option("--cpu-profile", a->cpu,
                     "CPU energy profile NAME|FILE used when RAPL is missing; auto: the profile whose \"match\" fits "
                     "the CPU model, else modeled CPU energy is unavailable")
          ->type_name("NAME|FILE")
          ->capture_default_str();
      sub.add_option("--bus-profile", a->bus, "bus energy profile")->type_name("NAME|FILE")->capture_default_str();
      sub.callback([a, &sub] { run_tables(*a, command_line(), options_of(sub)); });
    },
    50);

}  // namespace
}  // namespace bap::cli
