#include "energy/energy_interval.h"

#include <fmt/format.h>

#include <thread>

#include "base/error.h"
#include "energy/clock.h"

namespace bap {

EnergyInterval measure_energy_interval(const RaplReader& reader, const std::function<void()>& work,
                                       std::uint64_t frames_per_call, const EnergyIntervalOptions& options) {
  if (!work) throw UsageError("measure_energy_interval: no work given");
  if (options.min_interval.count() <= 0) throw UsageError("measure_energy_interval: the minimum interval must be positive");
  EnergyInterval r;
  const auto min_ns = static_cast<std::uint64_t>(options.min_interval.count());

  RaplSample before = reader.sample();
  std::uint64_t t0 = before.t_ns;
  do {
    work();
    ++r.repetitions;
  } while (steady_now_ns() - t0 < min_ns && r.repetitions < options.max_repetitions);
  RaplSample after = reader.sample();
  r.work_s = static_cast<double>(after.t_ns - before.t_ns) / 1e9;
  r.frames = r.repetitions * frames_per_call;
  auto gross = reader.joules_between(before, after, &r.warnings);

  std::vector<std::optional<double>> idle(gross.size());
  if (options.measure_idle) {
    auto span = std::chrono::nanoseconds(after.t_ns - before.t_ns);
    RaplSample idle0 = reader.sample();
    if (options.idle_wait) options.idle_wait(span);
    else std::this_thread::sleep_for(span);
    RaplSample idle1 = reader.sample();
    r.idle_s = static_cast<double>(idle1.t_ns - idle0.t_ns) / 1e9;
    idle = reader.joules_between(idle0, idle1, &r.warnings);
  }

  for (std::size_t i = 0; i < reader.domains().size(); ++i) {
    DomainEnergy d;
    d.domain = reader.domains()[i].name;
    d.source = reader.provenance_detail(i);
    d.gross_J = gross[i];
    if (!d.gross_J) {
      d.why_unavailable = d.source + ": counter read failed during the interval";
    } else {
      if (r.frames > 0) d.gross_per_frame_J = *d.gross_J / static_cast<double>(r.frames);
      if (idle[i] && r.idle_s > 0) {
        d.idle_power_W = *idle[i] / r.idle_s;
        d.net_J = *d.gross_J - *d.idle_power_W * r.work_s;
        if (r.frames > 0) d.net_per_frame_J = *d.net_J / static_cast<double>(r.frames);
        if (*d.net_J < 0)
          r.warnings.push_back(fmt::format("{}: net energy {:.6f} J is negative: the work's energy is within the idle "
                                           "noise; lengthen the interval",
                                           d.domain, *d.net_J));
      }
    }
    r.domains.push_back(std::move(d));
  }
  if (r.repetitions >= options.max_repetitions && r.work_s * 1e9 < static_cast<double>(min_ns))
    r.warnings.push_back(fmt::format("stopped at {} repetitions before the {} ms minimum interval", r.repetitions,
                                     options.min_interval.count() / 1e6));
  return r;
}

std::vector<Measurement> EnergyInterval::measurements() const {
  std::vector<Measurement> out;
  auto add = [&](const DomainEnergy& d, const std::string& name, const std::optional<double>& v, const char* unit,
                 const std::string& model_suffix, const std::string& why) {
    if (v) out.push_back({name, *v, unit, Provenance::measured(d.source + model_suffix)});
    else out.push_back(Measurement::unavailable(name, unit, why));
  };
  for (const auto& d : domains) {
    std::string base = "energy_" + d.domain;
    std::string reps = fmt::format(" over {} repetitions, {:.3f} s", repetitions, work_s);
    std::string net = fmt::format(" minus idle {:.3f} s", idle_s);
    std::string no_gross = d.why_unavailable;
    std::string no_idle = d.gross_J ? d.source + ": idle was not measured" : no_gross;
    add(d, base + "_gross", d.gross_J, "J", reps, no_gross);
    add(d, base + "_net", d.net_J, "J", reps + net, no_idle);
    add(d, base + "_gross_per_frame", d.gross_per_frame_J, "J", reps + fmt::format(", {} frames", frames),
        d.gross_J ? d.source + ": no frames decoded" : no_gross);
    add(d, base + "_net_per_frame", d.net_per_frame_J, "J", reps + net + fmt::format(", {} frames", frames), no_idle);
    add(d, "idle_power_" + d.domain, d.idle_power_W, "W", fmt::format(" idle {:.3f} s", idle_s), no_idle);
  }
  return out;
}

}  // namespace bap
