#include "energy/energy_window.h"

#include <fmt/format.h>

#include <algorithm>
#include <ctime>
#include <thread>

#include "base/error.h"
#include "energy/clock.h"

namespace bap {

double process_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

namespace {
void summarise(WindowEnergy& r) {
  double work_W = 0, idle_W = 0, per_frame = 0, bound = 0, cpu = 0;
  std::vector<double> figures;
  std::string why;
  for (std::size_t k = 0; k < r.pairs.size(); ++k) {
    const WindowPair& p = r.pairs[k];
    if (!p.work.energy_J || !p.idle.energy_J || p.frames == 0 || p.work_s <= 0 || p.idle_s <= 0) {
      const std::string w = !p.work.energy_J ? "work window: " + p.work.why
                            : !p.idle.energy_J ? "idle window: " + p.idle.why
                                               : std::string("no frames decoded");
      why += fmt::format("{}pair {}: {}", why.empty() ? "" : "; ", k + 1, w);
      continue;
    }
    const double pw = *p.work.energy_J / p.work_s, pi = *p.idle.energy_J / p.idle_s;
    const double frames = static_cast<double>(p.frames);
    const double e = (pw - pi) * p.work_s / frames;
    // The idle window's bound scales to the work window's length with its power.
    const double b = (p.work.uncertainty_J + p.idle.uncertainty_J * p.work_s / p.idle_s) / frames;
    work_W += pw, idle_W += pi, per_frame += e, bound += b;
    cpu += (p.work_cpu_s - p.idle_cpu_s * p.work_s / p.idle_s) / frames;
    figures.push_back(e);
  }
  r.pairs_used = figures.size();
  if (figures.empty()) {
    r.why_unavailable = fmt::format("{}: no work/idle pair gave a figure ({})", r.source, why);
    return;
  }
  const double n = static_cast<double>(figures.size());
  r.work_power_W = work_W / n;
  r.idle_power_W = idle_W / n;
  r.net_per_frame_J = per_frame / n;
  r.uncertainty_per_frame_J = bound / n;  // the mean of bounded errors is bounded by the mean bound
  r.process_cpu_s_per_frame = cpu / n;
  if (figures.size() > 1)
    r.spread_per_frame_J = *std::max_element(figures.begin(), figures.end()) - *std::min_element(figures.begin(), figures.end());
}
}  // namespace

std::vector<WindowEnergy> measure_window_energy(const std::vector<WindowMeter*>& meters, const std::function<void()>& work,
                                                std::uint64_t frames_per_call, const WindowOptions& options) {
  if (!work) throw UsageError("measure_window_energy: no work given");
  if (options.window.count() <= 0) throw UsageError("measure_window_energy: the window must be positive");
  if (options.pairs < 1) throw UsageError("measure_window_energy: at least one work/idle pair");
  std::vector<WindowEnergy> out(meters.size());
  for (std::size_t m = 0; m < meters.size(); ++m) out[m].meter = meters[m]->name(), out[m].source = meters[m]->source();
  const auto window_ns = static_cast<std::uint64_t>(options.window.count());
  for (int k = 0; k < options.pairs; ++k) {
    WindowPair p;
    for (WindowMeter* m : meters) m->begin();
    const double c0 = process_cpu_seconds();
    const std::uint64_t t0 = steady_now_ns();
    do {
      work();
      ++p.repetitions;
    } while (steady_now_ns() - t0 < window_ns && p.repetitions < options.max_repetitions);
    const std::uint64_t t1 = steady_now_ns();
    p.work_cpu_s = process_cpu_seconds() - c0;
    std::vector<WindowReading> work_readings;
    for (WindowMeter* m : meters) work_readings.push_back(m->end());
    p.work_s = static_cast<double>(t1 - t0) / 1e9;
    p.frames = p.repetitions * frames_per_call;

    for (WindowMeter* m : meters) m->begin();
    const double c1 = process_cpu_seconds();
    const std::uint64_t i0 = steady_now_ns();
    const auto span = std::chrono::nanoseconds(t1 - t0);
    if (options.idle_wait) options.idle_wait(span);
    else std::this_thread::sleep_for(span);
    const std::uint64_t i1 = steady_now_ns();
    p.idle_cpu_s = process_cpu_seconds() - c1;
    p.idle_s = static_cast<double>(i1 - i0) / 1e9;
    for (std::size_t m = 0; m < meters.size(); ++m) {
      WindowPair q = p;
      q.work = work_readings[m];
      q.idle = meters[m]->end();
      out[m].pairs.push_back(std::move(q));
    }
  }
  for (auto& r : out) summarise(r);
  return out;
}

Measurement WindowEnergy::per_frame() const {
  if (!net_per_frame_J) return Measurement::unavailable("energy_per_frame", "J", why_unavailable);
  std::string how;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    how += fmt::format("; pair {}: work {:.1f} s ({}), idle {:.1f} s ({})", k + 1, pairs[k].work_s,
                       pairs[k].work.energy_J ? pairs[k].work.detail : pairs[k].work.why, pairs[k].idle_s,
                       pairs[k].idle.energy_J ? pairs[k].idle.detail : pairs[k].idle.why);
  return {"energy_per_frame", *net_per_frame_J, "J",
          Provenance::measured(fmt::format("{}, work minus idle over {} of {} interleaved window pairs, ± {:.3g} J per frame "
                                           "(bound from the reading's resolution){}",
                                           source, pairs_used, pairs.size(), *uncertainty_per_frame_J, how))};
}

Measurement WindowEnergy::uncertainty() const {
  if (!uncertainty_per_frame_J) return Measurement::unavailable("energy_per_frame_uncertainty", "J", why_unavailable);
  return {"energy_per_frame_uncertainty", *uncertainty_per_frame_J, "J",
          Provenance::measured(source + ": worst-case bound from the step size and update period")};
}

}  // namespace bap
