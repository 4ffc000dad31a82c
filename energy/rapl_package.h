#pragma once
// The package figure of a RAPL reading. Each socket has its own package counter ("package-0", "package-1"
// in powercap's intel-rapl:0, intel-rapl:1, or the perf power PMU's per-socket CPUs), so the machine's
// package energy is their sum; a figure from one socket of two would be about half the truth.
#include <string_view>

#include <nlohmann/json.hpp>

#include "energy/energy_interval.h"
#include "energy/measurement.h"

namespace bap {

// "package-0", "package-12": a top-level package domain; not "package-0:core", "psys" or "dram".
bool is_package_domain(std::string_view name);

struct PackageEnergy {
  // "energy_per_frame" [J]: the sum over every package domain of the net (idle-subtracted) energy per frame,
  // or of the gross one when any package lacks the net; unavailable when any package has neither.
  Measurement per_frame;
  // One object per package domain: domain, source, and each figure in J (or W), or "unavailable: <why>".
  nlohmann::json domains = nlohmann::json::array();
};

PackageEnergy package_energy(const EnergyInterval& interval);

}  // namespace bap
