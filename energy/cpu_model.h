#pragma once
// Where RAPL is missing: modeled CPU energy = cycles × joules per cycle, from a CPU profile.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "energy/measurement.h"

namespace bap {

struct CpuProfile {
  std::string name;
  std::string citation;
  std::string derivation;     // how nJ_per_cycle was obtained, e.g. "TDP / (cores × base clock)"
  double nJ_per_cycle = 0;
  std::optional<double> tdp_W, base_hz;
  std::optional<int> cores;
  std::vector<std::string> match;  // regexes (ECMAScript, case-insensitive) searched in the CPU model name
  std::filesystem::path file;      // where it was read from
};
// Reads a {"kind": "cpu", ...} profile: either "nJ_per_cycle", or "tdp_W", "cores" and "base_hz" to derive it.
CpuProfile load_cpu_profile(const std::filesystem::path& file);
// nJ/cycle = TDP / (cores × base clock): every core busy at base clock draws the TDP.
CpuProfile cpu_profile_from_tdp(std::string name, double tdp_W, int cores, double base_hz);

// The profile a run uses. Automatic choice: every energy/profiles/cpu/*.json whose "match" regex is found
// (std::regex_search, case-insensitive) in /proc/cpuinfo's model name; when several match, the longest
// matching text wins (the most specific), then the name. `--cpu-profile NAME|FILE` overrides the match.
struct CpuProfileChoice {
  std::optional<CpuProfile> profile;  // empty: modeled CPU energy is unavailable
  std::string rule;                   // how it was chosen: "matched 'EPYC 9654' in 'AMD EPYC 9654 ...'"
  std::string why_unavailable;        // "no CPU energy profile for <model>"
};
// `requested` empty (or "auto"): match `model_name` against the profiles in `dir`.
CpuProfileChoice choose_cpu_profile(const std::string& model_name, const std::string& requested,
                                    const std::filesystem::path& dir);

enum class CycleKind {
  core,           // perf cycles: core clock cycles
  tsc_reference,  // TSC reference cycles: constant rate; equals core cycles only at the TSC frequency
};

// energy [J] = cycles × nJ/cycle × 1e-9, labelled modeled with the profile and the cycle source.
// `cycles_source` names the meter ("perf:cycles", "tsc"). An unavailable input gives an unavailable result.
Measurement cpu_energy(const CpuProfile& profile, std::optional<double> cycles, CycleKind kind,
                       const std::string& cycles_source, const std::string& name = "energy_cpu");

}  // namespace bap
