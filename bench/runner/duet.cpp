#include "bench/runner/duet.h"

#include <fmt/format.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>

#include "base/error.h"
#include "bench/runner/duet_process.h"
#include "bench/runner/progress.h"
#include "reports/compare_stats.h"

namespace bap::bench {
namespace {

struct CellInfo {
  std::string key, folder, clip, motion, codec, measure, unit, meter;
};

struct Side {
  std::string name;  // "A", "B", "A'"
  std::unique_ptr<WorkerProcess> proc;
  std::vector<CellInfo> cells;
  std::string commit;
};

std::vector<std::string> words(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> w;
  for (std::string x; s >> x;) w.push_back(x);
  return w;
}

// The greeting and cell list, up to "ready".
void await_ready(Side& s, double timeout) {
  const std::string hello = s.proc->receive(timeout, "starting");
  const auto h = words(hello);
  if (h.size() < 3 || h[0] != "hello" || h[1] != "bapbench-duet")
    throw WorkerFailure(fmt::format("duet: worker {} ({}) is not a duet worker: it said '{}'", s.name, s.proc->command(),
                                    hello.substr(0, 80)),
                        false);
  if (h[2] != "1")
    throw WorkerFailure(fmt::format("duet: worker {} speaks protocol {}, this coordinator 1", s.name, h[2]), false);
  s.commit = h.size() > 3 ? h[3] : "";
  for (;;) {
    const auto w = words(s.proc->receive(timeout, "preparing its clips"));
    if (w.size() == 2 && w[0] == "ready") break;
    if (w.size() != 9 || w[0] != "cell")
      throw WorkerFailure(fmt::format("duet: worker {} ({}) sent an unreadable cell line", s.name, s.proc->command()), false);
    s.cells.push_back({w[1], w[2], w[3], w[4], w[5], w[6], w[7], w[8]});
  }
  s.proc->set_ready();
}

struct BatchAnswer {
  double median = 0;
  std::map<std::string, double> state;
};

BatchAnswer parse_batch(const Side& s, const std::string& line, const std::string& key) {
  const auto w = words(line);
  auto bad = [&] {
    return WorkerFailure(fmt::format("duet: worker {} ({}) answered '{}' to a batch of {}", s.name, s.proc->command(),
                                     line.substr(0, 80), key),
                         false);
  };
  if (w.size() < 2 || w[0] != "ok" || w[1].find_first_not_of("0123456789") != std::string::npos || w[1].size() > 6)
    throw bad();
  const std::size_t n = std::stoul(w[1]);
  if (n == 0 || w.size() != 2 + n + 4 || w[2 + n] != "state") throw bad();
  std::vector<double> v;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = std::strtod(w[2 + i].c_str(), nullptr);
    if (!(x > 0) || !std::isfinite(x)) throw bad();
    v.push_back(x);
  }
  BatchAnswer a;
  a.median = report::median_of(std::move(v));
  const char* names[] = {"running_tasks", "load_1min", "involuntary_switches"};
  for (int k = 0; k < 3; ++k)
    a.state[names[k]] = w[3 + n + k] == "-" ? NAN : std::strtod(w[3 + n + k].c_str(), nullptr);
  return a;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

// The cells both sides have, in A's order; the others are named in a note.
std::vector<CellInfo> common_cells(const std::vector<Side>& sides, std::vector<std::string>& notes) {
  std::set<std::string> in_b;
  for (const auto& c : sides[1].cells) in_b.insert(c.key);
  std::vector<CellInfo> cells;
  std::vector<std::string> only_a, only_b;
  std::set<std::string> in_a;
  for (const auto& c : sides[0].cells) {
    in_a.insert(c.key);
    if (in_b.count(c.key)) cells.push_back(c);
    else only_a.push_back(c.key);
  }
  for (const auto& c : sides[1].cells)
    if (!in_a.count(c.key)) only_b.push_back(c.key);
  if (cells.empty()) throw UsageError("duet: A and B have no cell in common (check --clips, --codecs, --cells)");
  if (!only_a.empty()) notes.push_back(fmt::format("only A has {} cell(s): {}", only_a.size(), join(only_a)));
  if (!only_b.empty()) notes.push_back(fmt::format("only B has {} cell(s): {}", only_b.size(), join(only_b)));
  return cells;
}

// One calibration per cell, on A: both sides then time the same number of calls, so a batch is the same
// work. Fills each cell's series with its identity and plan.
void calibrate_cells(const DuetOptions& o, Side& a, const std::vector<CellInfo>& cells, Progress& progress,
                     std::vector<report::DuetSeries>& series) {
  series.resize(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    progress.step("duet", "calibrating " + cells[i].key);
    a.proc->send(fmt::format("calibrate {} {}", cells[i].key, o.rep_seconds));
    const auto w = words(a.proc->receive(o.batch_timeout, "calibrating " + cells[i].key));
    if (w.size() != 3 || w[0] != "calls")
      throw WorkerFailure(fmt::format("duet: worker A ({}) answered no call count for {}", a.proc->command(), cells[i].key), false);
    auto& s = series[i];
    s.calls = std::max<std::size_t>(1, std::strtoul(w[1].c_str(), nullptr, 10));
    const double rep_s = std::max(1e-9, std::strtod(w[2].c_str(), nullptr));
    s.reps = static_cast<std::size_t>(std::clamp(std::round(o.batch_seconds / rep_s), 1.0, 25.0));
    s.key = cells[i].key;
    s.folder = cells[i].folder;
    s.clip = cells[i].clip;
    s.motion = cells[i].motion;
    s.codec = cells[i].codec;
    s.measure = cells[i].measure;
    s.unit = cells[i].unit;
    s.meter = cells[i].meter;
  }
}

// One round: every cell in a shuffled order, the sides in a shuffled order within each cell.
void time_round(const DuetOptions& o, std::vector<Side>& sides, std::vector<report::DuetSeries>& series, int round,
                std::mt19937_64& rng, std::vector<std::size_t>& order, std::vector<std::size_t>& who) {
  std::shuffle(order.begin(), order.end(), rng);
  for (std::size_t i : order) {
    std::shuffle(who.begin(), who.end(), rng);
    auto& ser = series[i];
    for (std::size_t k : who) {
      Side& s = sides[k];
      const std::string doing = fmt::format("timing {} (round {})", ser.key, round + 1);
      s.proc->send(fmt::format("batch {} {} {} {}", ser.key, ser.calls, ser.reps, round));
      const BatchAnswer a = parse_batch(s, s.proc->receive(o.batch_timeout, doing), ser.key);
      if (k == 0) {
        ser.a.push_back(a.median);
        ser.state_a.push_back(a.state);
      } else if (k == 1) {
        ser.b.push_back(a.median);
        ser.state_b.push_back(a.state);
      } else {
        ser.aa.push_back(a.median);
      }
    }
  }
}

}  // namespace

DuetPin parse_duet_pin(const std::string& t) {
  if (t == "same") return DuetPin::same;
  if (t == "swap") return DuetPin::swap;
  if (t == "none") return DuetPin::none;
  throw UsageError("--pin: '" + t + "' is not one of same, swap, none");
}

std::vector<std::string> split_args(const std::string& text) { return words(text); }

report::DuetInput run_duet(const DuetOptions& o) {
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  const int online = static_cast<int>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
  int cpu = o.pin_cpu >= 0 ? o.pin_cpu : ::sched_getcpu();
  if (cpu < 0) cpu = 0;
  const int other = online > 1 ? (cpu + 1) % online : cpu;
  const std::uint64_t seed =
      o.seed ? o.seed : static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  std::mt19937_64 rng(seed);

  // All workers start at once, so their preparation overlaps; each is pinned only after it.
  std::vector<Side> sides;
  auto start = [&](const std::string& name, const std::string& program, const std::vector<std::string>& own, int pin) {
    std::vector<std::string> argv{program, "worker"};
    argv.insert(argv.end(), o.worker_args.begin(), o.worker_args.end());
    if (o.pin != DuetPin::none) {
      argv.push_back("--pin-cpu");
      argv.push_back(std::to_string(pin));
    }
    argv.insert(argv.end(), own.begin(), own.end());
    Side s;
    s.name = name;
    s.proc = std::make_unique<WorkerProcess>(name, argv);
    sides.push_back(std::move(s));
  };
  start("A", o.program_a, o.args_a, cpu);
  start("B", o.program_b, o.args_b, o.pin == DuetPin::swap ? other : cpu);
  if (o.noise) start("A'", o.program_a, o.args_a, cpu);
  Progress progress(static_cast<std::size_t>(o.max_rounds), o.progress);
  progress.step("duet", "workers preparing their clips");
  for (auto& s : sides) await_ready(s, o.ready_timeout);
  const double prepare_s = std::chrono::duration<double>(clock::now() - t_start).count();

  report::DuetInput in;
  const std::vector<CellInfo> cells = common_cells(sides, in.notes);
  calibrate_cells(o, sides[0], cells, progress, in.series);

  const auto t_rounds = clock::now();
  int rounds = 0;
  std::vector<std::size_t> order(cells.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<std::size_t> who(sides.size());
  for (std::size_t i = 0; i < who.size(); ++i) who[i] = i;
  while (rounds < o.max_rounds &&
         (rounds < 3 || std::chrono::duration<double>(clock::now() - t_rounds).count() < o.max_time)) {
    if (o.pin == DuetPin::swap && rounds > 0)
      for (std::size_t k = 0; k < sides.size(); ++k) {
        // A (and A') and B trade CPUs every round.
        const bool first = (k == 1) == (rounds % 2 == 0);
        sides[k].proc->send(fmt::format("pin {}", first ? other : cpu));
        (void)sides[k].proc->receive(o.batch_timeout, "moving to another CPU");
      }
    time_round(o, sides, in.series, rounds, rng, order, who);
    ++rounds;
    progress.unit_done();
    progress.step("duet", fmt::format("round {} of at most {} ({} cells)", rounds, o.max_rounds, cells.size()));
  }
  const double rounds_s = std::chrono::duration<double>(clock::now() - t_rounds).count();
  for (auto& s : sides) s.proc->stop();
  progress.finish();

  in.run_a = "A: " + sides[0].proc->command();
  in.run_b = "B: " + sides[1].proc->command();
  in.threshold = o.threshold;
  in.confidence = o.confidence;
  in.noise = o.noise;
  if (!sides[0].commit.empty() && sides[0].commit != sides[1].commit)
    in.notes.push_back(fmt::format("A is commit {}, B commit {}", sides[0].commit, sides[1].commit));
  const char* pin_name = o.pin == DuetPin::same ? "same" : o.pin == DuetPin::swap ? "swap" : "none";
  in.meta = {{"rounds", rounds},
             {"max_rounds", o.max_rounds},
             {"max_time_s", o.max_time},
             {"seed", seed},
             {"pin", pin_name},
             {"pin_cpus", o.pin == DuetPin::none ? nlohmann::json(nullptr)
                                                 : o.pin == DuetPin::swap ? nlohmann::json({cpu, other}) : nlohmann::json({cpu})},
             {"batch_seconds", o.batch_seconds},
             {"rep_seconds", o.rep_seconds},
             {"prepare_s", prepare_s},
             {"rounds_s", rounds_s},
             {"wall_s", std::chrono::duration<double>(clock::now() - t_start).count()},
             {"commit_a", sides[0].commit},
             {"commit_b", sides[1].commit},
             {"workers", nlohmann::json::array()}};
  for (const auto& s : sides) in.meta["workers"].push_back({{"name", s.name}, {"command", s.proc->command()}});
  return in;
}

}  // namespace bap::bench
