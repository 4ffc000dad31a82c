#include "energy/cpu_model.h"

#include <fmt/format.h>

#include <cmath>

#include "codecs/common/error.h"
#include "energy/impl/profile_json.h"

namespace bap {

CpuProfile cpu_profile_from_tdp(std::string name, double tdp_W, int cores, double base_hz) {
  if (!(tdp_W > 0) || cores <= 0 || !(base_hz > 0) || !std::isfinite(tdp_W) || !std::isfinite(base_hz))
    throw UsageError("CPU profile: TDP, cores and base clock must be positive");
  CpuProfile p;
  p.name = std::move(name);
  p.tdp_W = tdp_W;
  p.cores = cores;
  p.base_hz = base_hz;
  p.nJ_per_cycle = tdp_W / (static_cast<double>(cores) * base_hz) * 1e9;
  p.derivation = fmt::format("TDP {} W / ({} cores × {} GHz)", tdp_W, cores, base_hz / 1e9);
  return p;
}

CpuProfile load_cpu_profile(const std::filesystem::path& file) {
  energy_impl::ProfileJson j(file, "cpu");
  std::string name = j.text("name");
  CpuProfile p;
  if (j.has("nJ_per_cycle")) {
    p.name = name;
    p.nJ_per_cycle = j.number("nJ_per_cycle", false);
    p.derivation = j.text("derivation");
  } else {
    double tdp = j.number("tdp_W", false), base = j.number("base_hz", false), cores = j.number("cores", false);
    if (cores != std::floor(cores) || cores > 1e6)
      throw InputError::whole_file(j.file(), "field \"cores\": must be a whole number");
    p = cpu_profile_from_tdp(name, tdp, static_cast<int>(cores), base);
  }
  p.citation = j.text_or("citation", "");
  return p;
}

Measurement cpu_energy(const CpuProfile& p, std::optional<double> cycles, CycleKind kind,
                       const std::string& cycles_source, const std::string& name) {
  if (!cycles || !std::isfinite(*cycles) || *cycles < 0)
    return Measurement::unavailable(name, "J", "cpu model: no cycle count (" + cycles_source + " unavailable)");
  std::string what = kind == CycleKind::core
                         ? "core cycles"
                         : "TSC reference cycles (equal to core cycles only if the core ran at the TSC rate)";
  return {name, *cycles * p.nJ_per_cycle * 1e-9, "J",
          Provenance::modeled(fmt::format("cpu:cycles×J/cycle profile={} {}nJ/cycle ({}) cycles={:.0f} {} from {}",
                                          p.name, p.nJ_per_cycle, p.derivation, *cycles, what, cycles_source))};
}

}  // namespace bap
