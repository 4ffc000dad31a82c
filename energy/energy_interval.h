#pragma once
// RAPL updates about every 1 ms and counts the whole package, so one decode is far too short to see.
// The harness repeats the work until the interval is long enough, measures idle over the same span,
// and reports gross, idle-subtracted net, and per-frame energy.
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "energy/measurement.h"
#include "energy/rapl.h"

namespace bap {

struct EnergyIntervalOptions {
  std::chrono::nanoseconds min_interval = std::chrono::milliseconds(200);
  bool measure_idle = true;
  std::uint64_t max_repetitions = 1'000'000'000;
  // Waits out the idle span; default std::this_thread::sleep_for. Tests inject one that drives a fixture.
  std::function<void(std::chrono::nanoseconds)> idle_wait;
};

struct DomainEnergy {
  std::string domain;               // "package-0"
  std::string source;               // Provenance detail of the reading: "rapl:powercap:intel-rapl:0 (package-0)"
  std::optional<double> gross_J;    // over all repetitions
  std::optional<double> idle_power_W;   // idle energy / idle span
  std::optional<double> net_J;      // gross − idle power × work span (may be negative within noise)
  std::optional<double> gross_per_frame_J, net_per_frame_J;
  std::string why_unavailable;      // set when gross_J is empty
};

struct EnergyInterval {
  std::uint64_t repetitions = 0;
  std::uint64_t frames = 0;         // repetitions × frames per call
  double work_s = 0, idle_s = 0;
  std::vector<DomainEnergy> domains;
  std::vector<std::string> warnings;

  // Per domain: energy_<d>_gross [J], energy_<d>_net [J], energy_<d>_gross_per_frame [J],
  // energy_<d>_net_per_frame [J], idle_power_<d> [W]; measured by the reader, or unavailable with the reason.
  std::vector<Measurement> measurements() const;
};

// Runs `work` (which decodes `frames_per_call` frames) until at least options.min_interval has passed,
// reading `reader` before and after, then (if measure_idle) idles for the same span and reads again.
EnergyInterval measure_energy_interval(const RaplReader& reader, const std::function<void()>& work,
                                       std::uint64_t frames_per_call, const EnergyIntervalOptions& options = {});

}  // namespace bap
