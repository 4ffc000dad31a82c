#pragma once
// Where RAPL is missing: modeled CPU energy = cycles × joules per cycle, from a CPU profile.
#include <filesystem>
#include <optional>
#include <string>

#include "energy/measurement.h"

namespace bap {

struct CpuProfile {
  std::string name;
  std::string citation;
  std::string derivation;     // how nJ_per_cycle was obtained, e.g. "TDP / (cores × base clock)"
  double nJ_per_cycle = 0;
  std::optional<double> tdp_W, base_hz;
  std::optional<int> cores;
};
// Reads a {"kind": "cpu", ...} profile: either "nJ_per_cycle", or "tdp_W", "cores" and "base_hz" to derive it.
CpuProfile load_cpu_profile(const std::filesystem::path& file);
// nJ/cycle = TDP / (cores × base clock): every core busy at base clock draws the TDP.
CpuProfile cpu_profile_from_tdp(std::string name, double tdp_W, int cores, double base_hz);

enum class CycleKind {
  core,           // perf cycles: core clock cycles
  tsc_reference,  // TSC reference cycles: constant rate; equals core cycles only at the TSC frequency
};

// energy [J] = cycles × nJ/cycle × 1e-9, labelled modeled with the profile and the cycle source.
// `cycles_source` names the meter ("perf:cycles", "tsc"). An unavailable input gives an unavailable result.
Measurement cpu_energy(const CpuProfile& profile, std::optional<double> cycles, CycleKind kind,
                       const std::string& cycles_source, const std::string& name = "energy_cpu");

}  // namespace bap
