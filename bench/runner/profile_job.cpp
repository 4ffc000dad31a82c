#include "bench/runner/profile_job.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "bench/runner/study.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "base/resources.h"
#include "base/spawn.h"
#include "reports/csv.h"

namespace bap::bench {
namespace {
namespace fs = std::filesystem;
using report::CsvTable;

struct Dump {
  std::vector<std::string> events;
  std::vector<double> values;
  double get(const std::string& e) const {
    for (std::size_t i = 0; i < events.size() && i < values.size(); ++i)
      if (events[i] == e) return values[i];
    return std::nan("");
  }
};

// Parses every callgrind dump in `dir`: "desc: Trigger: Client Request: NAME", "events:", "summary:".
std::map<std::string, Dump> read_dumps(const fs::path& dir) {
  std::map<std::string, Dump> dumps;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind("cg.out.", 0) != 0) continue;
    std::ifstream in(e.path());
    std::string line, name;
    Dump d;
    while (std::getline(in, line)) {
      if (line.rfind("desc: Trigger: Client Request: ", 0) == 0) name = line.substr(31);
      else if (line.rfind("events: ", 0) == 0) {
        std::istringstream s(line.substr(8));
        for (std::string t; s >> t;) d.events.push_back(t);
      } else if (line.rfind("summary: ", 0) == 0) {
        std::istringstream s(line.substr(9));
        for (double v; s >> v;) d.values.push_back(v);
      }
    }
    if (!name.empty()) dumps[name] = d;
  }
  return dumps;
}

fs::path driver_path(const ProfileJob& a) {
  if (!a.driver.empty()) return a.driver;
  char self[4096];
  ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n > 0) {
    self[n] = 0;
    fs::path p = fs::path(self).parent_path() / "bapbench_profile";
    if (fs::exists(p)) return p;
  }
  throw UsageError("cannot find bapbench_profile beside bapbench; pass --driver");
}

std::vector<std::string> driver_args(const ProfileJob& a, const fs::path& manifest) {
  std::vector<std::string> v = {"--reps", std::to_string(a.reps), "--manifest", manifest.string()};
  if (!a.clips.empty()) v.insert(v.end(), {"--clips", a.clips});
  if (!a.codecs.empty()) v.insert(v.end(), {"--codecs", a.codecs});
  return v;
}

// The log's last non-empty line, quoted, so a CI log shows why valgrind stopped ("" when there is none).
std::string last_log_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last.empty() ? std::string() : fmt::format(": \"{}\"", last.substr(0, 300));
}

std::map<std::string, Dump> callgrind_run(const ProfileJob& a, const fs::path& driver, const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<std::string> argv = {a.valgrind, "--tool=callgrind", "--collect-atstart=no", "--dump-instr=no",
                                   a.cache_sim ? "--cache-sim=yes" : "--cache-sim=no",
                                   "--callgrind-out-file=" + (dir / "cg.out").string(), driver.string()};
  for (auto& x : driver_args(a, dir / "manifest.csv")) argv.push_back(std::move(x));
  SpawnOptions o;
  o.err_file = dir / "valgrind.log";
  const SpawnResult r = spawn(argv, o);
  if (!r.ok())
    throw IoError(dir.string(), fmt::format("valgrind run failed ({}){}; see {} (command: {})",
                                            r.error.empty() ? fmt::format("exit status {}", r.exit_code) : r.error,
                                            last_log_line(dir / "valgrind.log"), (dir / "valgrind.log").string(),
                                            fmt::join(argv, " ")));
  return read_dumps(dir);
}

// a.runs callgrind runs; every run must give identical counts.
std::vector<std::map<std::string, Dump>> deterministic_runs(const ProfileJob& a, const fs::path& driver, const fs::path& work) {
  std::vector<std::map<std::string, Dump>> runs;
  for (int r = 0; r < std::max(1, a.runs); ++r) runs.push_back(callgrind_run(a, driver, work / fmt::format("run{}", r)));
  for (std::size_t r = 1; r < runs.size(); ++r)
    for (const auto& [name, d] : runs[0]) {
      auto it = runs[r].find(name);
      if (it == runs[r].end() || it->second.values != d.values)
        throw std::runtime_error(fmt::format("callgrind counts of {} differ between run 1 and run {}: not deterministic",
                                             name, r + 1));
    }
  return runs;
}

// The committed instructions per frame, by "codec/clip"; empty when there is no baseline.
std::map<std::string, double> baseline_counts(const fs::path& baseline) {
  std::map<std::string, double> base;
  if (!fs::exists(baseline)) return base;
  CsvTable b = report::read_csv(baseline);
  for (std::size_t r = 0; r < b.rows().size(); ++r)
    base[b.at(r, "codec") + "/" + b.at(r, "clip")] = std::stod(b.at(r, "instructions_per_frame"));
  return base;
}

}  // namespace

int run_profile_job(const ProfileJob& a) {
  const fs::path driver = driver_path(a);
  const std::string vg_version = capture_output({a.valgrind, "--version"});
  if (vg_version.empty()) throw UsageError("valgrind not found (scripts/setup installs it); --valgrind PATH");
  const fs::path work = a.work.empty() ? fs::temp_directory_path() / fmt::format("bapbench-profile.{}", ::getpid())
                                       : fs::path(a.work);
  fs::remove_all(work);
  const std::vector<std::map<std::string, Dump>> runs = deterministic_runs(a, driver, work);
  CsvTable manifest = report::read_csv(work / "run0" / "manifest.csv");
  // A native run for the real counters, where the machine has them.
  std::optional<CsvTable> native;
  if (a.perf) {
    const fs::path nm = work / "native-manifest.csv";
    std::vector<std::string> argv = {driver.string()};
    for (auto& x : driver_args(a, nm)) argv.push_back(std::move(x));
    SpawnOptions o;
    o.out = SpawnOptions::Stream::null;
    if (spawn(argv, o).ok()) native = report::read_csv(nm);
  }
  const fs::path baseline = a.baseline.empty() ? resource_path("bench/baseline/decode-profile.csv")
                                               : fs::path(a.baseline);
  const std::map<std::string, double> base = a.update_baseline ? std::map<std::string, double>{} : baseline_counts(baseline);

  std::vector<std::string> h = {"codec", "clip", "frames", "values", "compressed_bytes", "reps", "instructions",
                                "instructions_per_frame", "instructions_per_value", "instructions_per_compressed_byte"};
  if (a.cache_sim)
    for (const char* c : {"l1d_misses_per_frame", "ll_misses_per_frame", "l1i_misses_per_frame"}) h.push_back(c);
  for (const char* c : {"baseline_instructions_per_frame", "change_pct", "status", "instructions_source",
                        "perf_cycles_per_frame", "perf_cycles_source", "perf_instructions_per_frame",
                        "perf_instructions_source"})
    h.push_back(c);
  CsvTable out(h);
  CsvTable new_base({"codec", "clip", "frames", "reps", "instructions_per_frame", "valgrind", "compiler", "cxx_flags"});
  bool regression = false;
  std::map<std::string, std::map<std::string, double>> per_clip;  // clip → codec → instr/frame
  std::string text = fmt::format("{:<11} {:<6} {:>16} {:>16} {:>9}  {}\n", "codec", "clip", "instr/frame", "baseline",
                                 "change", "status");
  for (std::size_t r = 0; r < manifest.rows().size(); ++r) {
    const std::string codec = manifest.at(r, "codec"), clip = manifest.at(r, "clip"), key = manifest.at(r, "dump");
    auto it = runs[0].find(key);
    if (it == runs[0].end()) throw std::runtime_error("no callgrind dump for " + key);
    const double frames = std::stod(manifest.at(r, "frames")), values = std::stod(manifest.at(r, "values"));
    const double bytes = std::stod(manifest.at(r, "compressed_bytes")), reps = std::stod(manifest.at(r, "reps"));
    const double ir = it->second.get("Ir");
    const double ipf = ir / (reps * frames);
    per_clip[clip][codec] = ipf;
    out.cell(codec).cell(clip).cell(manifest.at(r, "frames")).cell(manifest.at(r, "values")).cell(manifest.at(r, "compressed_bytes"));
    out.cell(manifest.at(r, "reps")).cell(ir, 0).cell(ipf, 2).cell(ir / (reps * values), 4).cell(ir / (reps * bytes), 4);
    if (a.cache_sim) {
      const Dump& d = it->second;
      out.cell((d.get("D1mr") + d.get("D1mw")) / (reps * frames), 3).cell((d.get("DLmr") + d.get("DLmw")) / (reps * frames), 3);
      out.cell(d.get("I1mr") / (reps * frames), 3);
    }
    std::string status = "new";
    std::optional<double> b, change;
    if (auto bi = base.find(key); bi != base.end()) {
      b = bi->second;
      change = (ipf - *b) / *b * 100.0;
      status = *change > a.tolerance_pct ? "REGRESSION" : (*change < -a.tolerance_pct ? "improved" : "ok");
      if (*change > a.tolerance_pct) regression = true;
    } else if (a.update_baseline) {
      status = "baseline";
    }
    out.cell(b, 2).cell(change, 3).cell(status).cell("measured:valgrind callgrind Ir (" + vg_version + ")");
    bool have_native = false;
    if (native)
      for (std::size_t k = 0; k < native->rows().size(); ++k)
        if (native->at(k, "dump") == key) {
          out.cell(native->at(k, "perf_cycles_per_frame")).cell(native->at(k, "perf_cycles_source"));
          out.cell(native->at(k, "perf_instructions_per_frame")).cell(native->at(k, "perf_instructions_source"));
          have_native = true;
        }
    if (!have_native) out.cell("").cell("unavailable:native run skipped").cell("").cell("unavailable:native run skipped");
    out.end_row();
    new_base.cell(codec).cell(clip).cell(manifest.at(r, "frames")).cell(manifest.at(r, "reps")).cell(ipf, 2);
    new_base.cell(vg_version).cell(a.compiler).cell(a.cxx_flags);
    new_base.end_row();
    text += fmt::format("{:<11} {:<6} {:>16.1f} {:>16} {:>9}  {}\n", codec, clip, ipf, b ? fmt::format("{:.1f}", *b) : "-",
                        change ? fmt::format("{:+.2f}%", *change) : "-", status);
  }
  out.write(a.out);
  // Every codec against the study's budget codec (the paper's baseline), per clip.
  const std::string base_codec = study_rows({}).front().entry->name;
  text += fmt::format("\nDecode instructions per frame over {}'s:\n", base_codec);
  for (const auto& [clip, m] : per_clip) {
    if (!m.count(base_codec)) continue;
    std::string line;
    for (const auto& [codec, v] : m)
      if (codec != base_codec) line += fmt::format("{}{} {:.5f}", line.empty() ? "" : ", ", codec, v / m.at(base_codec));
    text += fmt::format("  {}: {}\n", clip, line);
  }
  fmt::print("{}", text);
  fmt::print("deterministic over {} callgrind run(s); {}; wrote {}\n", runs.size(), vg_version, a.out);
  if (a.update_baseline) {
    new_base.write(baseline);
    fmt::print("baseline rewritten: {} (commit it, and say why in the message)\n", baseline.string());
  } else if (base.empty()) {
    fmt::print("no baseline at {}: nothing gated (create one with --update-baseline)\n", baseline.string());
  } else if (regression) {
    fmt::print(stderr, "bapbench: decode cost regression above {}% (see {})\n", a.tolerance_pct, a.out);
  }
  fs::remove_all(work);
  return regression && !a.update_baseline && !base.empty() ? kExitFailure : kExitOk;
}


}  // namespace bap::bench
