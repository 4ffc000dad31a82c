#include "energy/rapl_package.h"

#include <fmt/format.h>

#include <cctype>

namespace bap {

bool is_package_domain(std::string_view name) {
  constexpr std::string_view prefix = "package-";
  if (name.substr(0, prefix.size()) != prefix || name.size() == prefix.size()) return false;
  for (char c : name.substr(prefix.size()))
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

PackageEnergy package_energy(const EnergyInterval& e) {
  PackageEnergy out;
  std::vector<const DomainEnergy*> packages;
  for (const auto& d : e.domains)
    if (is_package_domain(d.domain)) packages.push_back(&d);
  for (const DomainEnergy* d : packages) {
    auto fig = [&](const std::optional<double>& v, const char* what) -> nlohmann::json {
      if (v) return *v;
      return "unavailable: " + (d->why_unavailable.empty() ? std::string(what) + " not measured" : d->why_unavailable);
    };
    out.domains.push_back({{"domain", d->domain},
                           {"source", d->source},
                           {"gross_J", fig(d->gross_J, "gross energy")},
                           {"net_J", fig(d->net_J, "idle")},
                           {"gross_per_frame_J", fig(d->gross_per_frame_J, "gross energy")},
                           {"net_per_frame_J", fig(d->net_per_frame_J, "idle")},
                           {"idle_power_W", fig(d->idle_power_W, "idle")}});
  }
  if (packages.empty()) {
    out.per_frame = Measurement::unavailable("energy_per_frame", "J", "RAPL reader has no package domain");
    return out;
  }
  bool all_net = true, all_gross = true;
  for (const DomainEnergy* d : packages) {
    all_net = all_net && d->net_per_frame_J.has_value();
    all_gross = all_gross && d->gross_per_frame_J.has_value();
  }
  if (!all_gross) {
    std::string why;
    for (const DomainEnergy* d : packages)
      if (!d->gross_per_frame_J)
        why += fmt::format("{}{}: {}", why.empty() ? "" : "; ", d->domain,
                           d->why_unavailable.empty() ? "no reading" : d->why_unavailable);
    out.per_frame = Measurement::unavailable("energy_per_frame", "J", why);
    return out;
  }
  double sum = 0;
  std::string parts;
  for (const DomainEnergy* d : packages) {
    const double v = all_net ? *d->net_per_frame_J : *d->gross_per_frame_J;
    sum += v;
    parts += fmt::format("{}{} {:.6g} J", parts.empty() ? "" : " + ", d->source, v);
  }
  const std::string kind = all_net ? "net of idle" : "gross";
  const std::string detail = packages.size() == 1
                                 ? packages.front()->source + " " + kind
                                 : fmt::format("sum of {} packages: {} per frame, {}", packages.size(), parts, kind);
  out.per_frame = {"energy_per_frame", sum, "J", Provenance::measured(detail), 1.0};
  return out;
}

}  // namespace bap
