#include "bench/runner/runner.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "energy/clock.h"
#include "energy/rapl_package.h"

namespace bap::bench {

Stat Stat::of(std::vector<double> v) {
  Stat s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  const std::size_t k = v.size() / 2;
  s.median = v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
  return s;
}

Runner::Runner(RunnerOptions options) : options_(std::move(options)) {
  if (options_.counters && !options_.events.empty())
    counters_ = std::make_unique<CounterGroup>(options_.events);
  if (options_.rapl) {
    RaplOptions ro;
    ro.force = options_.rapl_force;
    RaplSelection sel = select_rapl(ro);
    rapl_reader_ = std::move(sel.reader);
    if (!rapl_reader_) rapl_why_ = "no RAPL reader: " + sel.why_none();
  } else {
    rapl_why_ = "RAPL not requested (--meters)";
  }
}

Runner::~Runner() = default;

const std::vector<CounterEvent>& Runner::counter_events() const {
  static const std::vector<CounterEvent> none;
  return counters_ ? counters_->events() : none;
}

std::string Runner::rapl_status() const {
  return rapl_reader_ ? "available: " + rapl_reader_->name() : rapl_why_;
}

OpMeasurement Runner::run(const std::string& label, const std::function<void()>& op, std::size_t frames,
                          std::size_t values) {
  OpMeasurement r;
  r.label = label;
  r.frames_per_call = frames;
  r.values_per_call = values;
  r.tsc_hz = tsc_supported() ? tsc_calibration().hz : 0;
  for (int i = 0; i < options_.warmup; ++i) op();

  const bool have_counters = counters_ && counters_->opened_count() > 0;
  const std::size_t nev = counters_ ? counters_->events().size() : 0;
  std::vector<double> wall, tsc;
  std::vector<std::vector<double>> ev(nev);
  std::vector<double> running(nev, 0.0);
  ClockMeter clock;
  double total_s = 0;
  while ((static_cast<int>(wall.size()) < options_.min_reps || total_s < options_.min_seconds) &&
         static_cast<int>(wall.size()) < options_.max_reps) {
    if (have_counters) counters_->start();
    clock.start();
    op();
    clock.stop();
    if (have_counters) counters_->stop();
    wall.push_back(static_cast<double>(clock.elapsed_ns()));
    if (tsc_supported()) tsc.push_back(static_cast<double>(clock.elapsed_tsc()));
    total_s += static_cast<double>(clock.elapsed_ns()) * 1e-9;
    for (std::size_t e = 0; have_counters && e < nev; ++e)
      if (auto v = counters_->value(e)) {
        ev[e].push_back(v->value);
        running[e] = v->running_fraction;
      }
  }
  r.reps = wall.size();
  r.wall_ns = Stat::of(wall);
  if (!tsc.empty()) r.tsc = Stat::of(tsc);

  if (counters_) {
    const auto& events = counters_->events();
    for (std::size_t e = 0; e < nev; ++e) {
      CounterFigure f;
      f.event = events[e].name;
      f.unit = events[e].unit;
      if (events[e].opened && !ev[e].empty()) {
        f.per_call = Stat::of(ev[e]);
        f.provenance = Provenance::measured("perf:" + events[e].name);
        f.running_fraction = running[e];
      } else {
        f.provenance = Provenance::unavailable(
            events[e].opened ? "perf:" + events[e].name + " opened but never scheduled (running time 0)"
                             : "perf:" + events[e].name + ": " + events[e].reason);
      }
      r.counters.push_back(std::move(f));
    }
  }

  if (rapl_reader_) {
    EnergyIntervalOptions eo;
    eo.min_interval = std::chrono::nanoseconds(static_cast<long long>(options_.rapl_min_seconds * 1e9));
    eo.measure_idle = options_.rapl_idle;
    r.energy = measure_energy_interval(*rapl_reader_, op, frames, eo);
  } else {
    r.energy_unavailable = rapl_why_;
  }
  return r;
}

const CounterFigure* OpMeasurement::counter(const std::string& event) const {
  for (const auto& c : counters)
    if (c.event == event) return &c;
  return nullptr;
}

namespace {
double per_frame(double per_call, std::size_t frames) { return frames ? per_call / static_cast<double>(frames) : 0; }
}  // namespace

Measurement OpMeasurement::cycles_per_frame() const {
  if (const CounterFigure* c = counter("cycles"); c && c->per_call)
    return {"cycles_per_frame", per_frame(c->per_call->median, frames_per_call), "cycles", c->provenance,
            c->running_fraction};
  std::string why_no_perf = "perf:cycles not requested";
  if (const CounterFigure* c = counter("cycles")) why_no_perf = c->provenance.detail;
  if (tsc)
    return {"cycles_per_frame", per_frame(tsc->median, frames_per_call), "reference cycles",
            Provenance::measured(fmt::format("tsc reference cycles at {:.0f} Hz, not core cycles ({})", tsc_hz,
                                             why_no_perf)),
            1.0};
  return Measurement::unavailable("cycles_per_frame", "cycles", why_no_perf + "; no TSC on this CPU");
}

Measurement OpMeasurement::instructions_per_frame() const {
  if (const CounterFigure* c = counter("instructions"); c && c->per_call)
    return {"instructions_per_frame", per_frame(c->per_call->median, frames_per_call), "instructions", c->provenance,
            c->running_fraction};
  const CounterFigure* c = counter("instructions");
  return Measurement::unavailable("instructions_per_frame", "instructions",
                                  c ? c->provenance.detail : "perf:instructions not requested");
}

Measurement OpMeasurement::wall_ns_per_frame() const {
  return {"wall_ns_per_frame", per_frame(wall_ns.median, frames_per_call), "ns",
          Provenance::measured("steady_clock"), 1.0};
}

Measurement OpMeasurement::rapl_energy_per_frame_J() const {
  if (!energy) return Measurement::unavailable("energy_per_frame", "J", energy_unavailable);
  return package_energy(*energy).per_frame;  // every package domain summed (multi-socket)
}

OpMeasurement measure_decode(Runner& runner, const std::string& label, const Codec& codec,
                             std::span<const std::byte> bytes, const MotionMatrix& reference, MotionMatrix& out) {
  if (out.rows() != reference.rows() || out.cols() != reference.cols())
    throw std::logic_error("measure_decode: output not preallocated to the reference's shape");
  const std::string file = label;
  out.setConstant(std::numeric_limits<float>::quiet_NaN());
  OpMeasurement m = runner.run(label, [&] { codec.decode(bytes, out, file); },
                               static_cast<std::size_t>(reference.rows()),
                               static_cast<std::size_t>(reference.size()));
  // bit-for-bit: a NaN left anywhere, or any differing value, fails
  if (std::memcmp(out.data(), reference.data(), sizeof(float) * static_cast<std::size_t>(reference.size())) != 0)
    throw std::runtime_error("decode of " + label + " under the runner differs from its reference output");
  return m;
}

}  // namespace bap::bench
