#include "energy/cpu_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <regex>

#include "base/error.h"
#include "energy/clock.h"
#include "energy/impl/profile_json.h"
#include "energy/profiles.h"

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
  p.file = file;
  p.match = j.strings_or_empty("match");
  for (const auto& m : p.match) {
    try {
      std::regex re(m, std::regex::ECMAScript | std::regex::icase);
    } catch (const std::regex_error& e) {
      throw InputError::whole_file(j.file(), "field \"match\": '" + m + "' is not a regular expression: " + e.what());
    }
  }
  return p;
}

CpuProfileChoice choose_cpu_profile(const std::string& model_name, const std::string& requested,
                                    const std::filesystem::path& dir) {
  CpuProfileChoice c;
  if (!requested.empty() && requested != "auto") {
    std::filesystem::path p(requested);
    std::error_code ec;
    if (!(p.extension() == ".json" && std::filesystem::is_regular_file(p, ec))) {
      p = dir / (requested + ".json");
      if (!std::filesystem::is_regular_file(p, ec)) p = find_energy_profile("cpu", requested);  // throws, naming the known
    }
    c.profile = load_cpu_profile(p);
    c.rule = fmt::format("--cpu-profile {} (CPU model '{}')", requested, model_name);
    return c;
  }
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::size_t best_len = 0;
  std::string best_text;
  for (const auto& f : files) {
    CpuProfile p = load_cpu_profile(f);
    for (const auto& m : p.match) {
      std::smatch hit;
      if (!std::regex_search(model_name, hit, std::regex(m, std::regex::ECMAScript | std::regex::icase))) continue;
      const std::size_t len = static_cast<std::size_t>(hit.length(0));
      if (!c.profile || len > best_len) {
        best_len = len;
        best_text = hit.str(0);
        c.profile = p;
      }
    }
  }
  if (!c.profile) {
    c.why_unavailable = fmt::format("no CPU energy profile for {} (none in {} matches; name one with --cpu-profile)",
                                    model_name.empty() ? std::string("an unknown CPU model") : "'" + model_name + "'",
                                    dir.string());
    return c;
  }
  c.rule = fmt::format("matched '{}' in CPU model '{}'", best_text, model_name);
  return c;
}

Measurement cpu_energy(const CpuProfile& p, std::optional<double> cycles, CycleKind kind,
                       const std::string& cycles_source, const std::string& name) {
  if (!cycles || !std::isfinite(*cycles) || *cycles < 0)
    return Measurement::unavailable(name, "J", "cpu model: no cycle count (" + cycles_source + " unavailable)");
  std::string what = "core cycles";
  if (kind != CycleKind::core)
    what = tsc_is_x86() ? "TSC reference cycles (equal to core cycles only if the core ran at the TSC rate)"
                        : fmt::format("{} reference ticks (not core cycles: the timer's rate is fixed)",
                                      reference_counter_label());
  return {name, *cycles * p.nJ_per_cycle * 1e-9, "J",
          Provenance::modeled(fmt::format("cpu:cycles×J/cycle profile={} {}nJ/cycle ({}) cycles={:.0f} {} from {}",
                                          p.name, p.nJ_per_cycle, p.derivation, *cycles, what, cycles_source))};
}

}  // namespace bap
