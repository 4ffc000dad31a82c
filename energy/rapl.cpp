#include "energy/rapl.h"

#include <fmt/format.h>

#include "base/error.h"
#include "energy/clock.h"

namespace bap {

std::string_view to_string(RaplSource source) {
  switch (source) {
    case RaplSource::powercap: return "powercap";
    case RaplSource::perf: return "perf";
    case RaplSource::msr: break;
  }
  return "msr";
}

RaplSource parse_rapl_source(std::string_view text) {
  if (text == "powercap") return RaplSource::powercap;
  if (text == "perf") return RaplSource::perf;
  if (text == "msr") return RaplSource::msr;
  throw UsageError(fmt::format("unknown RAPL source '{}' (known: powercap, perf, msr)", text));
}

std::uint64_t rapl_counter_delta(std::uint64_t start, std::uint64_t end, std::uint64_t wrap_modulus) {
  if (end >= start || wrap_modulus == 0) return end - start;  // modulus 0: 64-bit, unsigned wrap is exact
  return end + (wrap_modulus - start);
}

std::optional<std::string> multiple_wrap_warning(const RaplDomain& d, double seconds) {
  if (d.wrap_modulus == 0 || d.max_power_w <= 0) return std::nullopt;
  double range_j = static_cast<double>(d.wrap_modulus) * d.joules_per_unit;
  double wrap_s = range_j / d.max_power_w;
  if (seconds < wrap_s) return std::nullopt;
  return fmt::format(
      "{}: the {:.1f} s interval may wrap the counter more than once (range {:.0f} J is used up in {:.1f} s at {:.0f} W{}); "
      "the reading may be low, use shorter intervals",
      d.name, seconds, range_j, wrap_s, d.max_power_w, d.max_power_known ? "" : ", an assumed maximum");
}

std::vector<std::optional<double>> RaplReader::joules_between(const RaplSample& a, const RaplSample& b,
                                                              std::vector<std::string>* warnings) const {
  std::vector<std::optional<double>> out(domains_.size());
  double seconds = b.t_ns > a.t_ns ? static_cast<double>(b.t_ns - a.t_ns) / 1e9 : 0.0;
  for (std::size_t i = 0; i < domains_.size(); ++i) {
    if (i >= a.raw.size() || i >= b.raw.size() || !a.raw[i] || !b.raw[i]) continue;
    const RaplDomain& d = domains_[i];
    out[i] = static_cast<double>(rapl_counter_delta(*a.raw[i], *b.raw[i], d.wrap_modulus)) * d.joules_per_unit;
    if (warnings)
      if (auto w = multiple_wrap_warning(d, seconds)) warnings->push_back(*w);
  }
  return out;
}

std::string RaplReader::name() const { return "rapl:" + std::string(to_string(source())); }

std::string RaplReader::provenance_detail(std::size_t i) const {
  return fmt::format("rapl:{}:{} ({})", to_string(source()), domains_.at(i).id, domains_.at(i).name);
}

std::vector<Measurement> RaplReader::read() const {
  auto joules = joules_between(first_, second_);
  std::vector<Measurement> out;
  for (std::size_t i = 0; i < domains_.size(); ++i) {
    std::string name = "energy_" + domains_[i].name;
    if (joules[i])
      out.push_back({name, *joules[i], "J", Provenance::measured(provenance_detail(i))});
    else
      out.push_back(Measurement::unavailable(name, "J", provenance_detail(i) + ": counter read failed"));
  }
  for (const auto& [name, why] : skipped_)
    out.push_back(Measurement::unavailable("energy_" + name, "J", name + ": " + why));
  return out;
}

std::string RaplSelection::why_none() const {
  std::string s;
  for (const auto& t : tried) {
    if (!s.empty()) s += "; ";
    s += fmt::format("{}: {}", to_string(t.source), t.detail);
  }
  return s.empty() ? "no RAPL source tried" : s;
}

RaplSelection select_rapl(const RaplOptions& options) {
  RaplSelection sel;
  const RaplSource order[] = {RaplSource::powercap, RaplSource::perf, RaplSource::msr};
  for (RaplSource s : order) {
    if (options.force && *options.force != s) continue;
    RaplOpen open;
    switch (s) {
      case RaplSource::powercap: open = open_powercap_reader(options.root); break;
      case RaplSource::perf: open = open_perf_power_reader(options.root, options.perf_opener); break;
      case RaplSource::msr: open = open_msr_reader(options.root, options.msr_cpu, options.msr); break;
    }
    RaplSourceStatus status{s, open.reader != nullptr, open.why_not};
    if (open.reader) {
      std::string names;
      for (const auto& d : open.reader->domains()) names += (names.empty() ? "" : ", ") + d.name;
      status.detail = "domains " + names;
      for (const auto& [n, why] : open.reader->skipped_domains()) status.detail += fmt::format("; {} skipped: {}", n, why);
    }
    sel.tried.push_back(std::move(status));
    if (open.reader && !sel.reader) {
      sel.reader = std::move(open.reader);
      break;
    }
  }
  return sel;
}

}  // namespace bap
