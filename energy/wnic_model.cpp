#include "energy/wnic_model.h"

#include <fmt/format.h>

#include <cmath>

#include "base/error.h"
#include "energy/impl/profile_json.h"

namespace bap {

WnicProfile paper_wnic_profile() {
  WnicProfile p;
  p.name = "paper-eq10";
  p.model = "eq10";
  p.citation = "Human Motion Capture Data Compression by Model-Based Indexing: A Power Aware Approach, TVCG 2007, eq. 10";
  p.receive_mW = 1425;
  p.sleep_mW = 177;
  p.bandwidths_bps = {128e3, 1e6, 4e6};
  return p;
}

WnicProfile load_wnic_profile(const std::filesystem::path& file) {
  energy_impl::ProfileJson j(file, "wnic");
  WnicProfile p;
  p.name = j.text("name");
  p.model = j.text("model");
  if (p.model != "eq10" && p.model != "linear")
    throw InputError::whole_file(j.file(), "field \"model\": \"" + p.model + "\" is not \"eq10\" or \"linear\"");
  p.citation = j.text_or("citation", "");
  p.receive_mW = j.number("receive_mW", true);
  p.sleep_mW = j.number("sleep_mW", true);
  p.bandwidths_bps = j.numbers("bandwidths_bps");
  if (p.model == "linear") {
    p.per_byte_uJ = j.number("per_byte_uJ", true);
    p.per_packet_uJ = j.number_or("per_packet_uJ", 0, true);
    double payload = j.number_or("packet_payload_bytes", 0, true);
    if (p.per_packet_uJ > 0 && payload < 1)
      throw InputError::whole_file(j.file(), "field \"packet_payload_bytes\": needed (>= 1) when per_packet_uJ > 0");
    if (payload > 1e9 || payload != std::floor(payload))
      throw InputError::whole_file(j.file(), "field \"packet_payload_bytes\": must be a whole number of bytes");
    p.packet_payload_bytes = static_cast<std::uint64_t>(payload);
    p.tail_mJ = j.number_or("tail_mJ", 0, true);
  } else {
    for (const char* k : {"per_byte_uJ", "per_packet_uJ", "packet_payload_bytes", "tail_mJ"})
      if (j.has(k)) throw InputError::whole_file(j.file(), std::string("field \"") + k + "\": only for model \"linear\"");
  }
  return p;
}

std::string format_bandwidth(double bps) {
  auto clean = [](double v) {
    std::string s = fmt::format("{:.3f}", v);
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
    return s;
  };
  if (bps >= 1e9) return clean(bps / 1e9) + "Gbps";
  if (bps >= 1e6) return clean(bps / 1e6) + "Mbps";
  if (bps >= 1e3) return clean(bps / 1e3) + "kbps";
  return clean(bps) + "bps";
}

WnicEnergy wnic_energy(const WnicProfile& p, std::uint64_t stream_bytes, double duration_s, double bandwidth_bps) {
  if (!(bandwidth_bps > 0) || !std::isfinite(bandwidth_bps))
    throw UsageError(fmt::format("WNIC model: bandwidth must be positive, got {}", bandwidth_bps));
  if (!(duration_s >= 0) || !std::isfinite(duration_s))
    throw UsageError(fmt::format("WNIC model: clip duration must be a non-negative number of seconds, got {}", duration_s));
  WnicEnergy e;
  e.bandwidth_bps = bandwidth_bps;
  e.stream_bytes = stream_bytes;
  e.duration_s = duration_s;
  e.receive_s = static_cast<double>(stream_bytes) * 8.0 / bandwidth_bps;  // S/B, S in bits
  e.realtime = e.receive_s <= duration_s;
  double sleep_s = e.realtime ? duration_s - e.receive_s : 0.0;
  e.energy_mJ = p.receive_mW * e.receive_s + p.sleep_mW * sleep_s;  // eq. 10
  std::string extra;
  if (p.model == "linear") {
    double packets = p.packet_payload_bytes > 0
                         ? std::ceil(static_cast<double>(stream_bytes) / static_cast<double>(p.packet_payload_bytes))
                         : 0.0;
    e.energy_mJ += (p.per_byte_uJ * static_cast<double>(stream_bytes) + p.per_packet_uJ * packets) / 1000.0 + p.tail_mJ;
    extra = fmt::format(" m={}uJ/B b={}uJ/packet payload={}B packets={} tail={}mJ", p.per_byte_uJ, p.per_packet_uJ,
                        p.packet_payload_bytes, packets, p.tail_mJ);
  }
  std::string label = p.model == "eq10" ? "wnic:eq10" : "wnic:" + p.name;
  e.provenance = Provenance::modeled(fmt::format(
      "{} profile={} E_R={}mJ/s E_S={}mJ/s B={} (kbps=1000bit/s) S={}B T={:.4f}s S/B={:.4f}s{}{}", label, p.name,
      p.receive_mW, p.sleep_mW, format_bandwidth(bandwidth_bps), stream_bytes, duration_s, e.receive_s, extra,
      e.realtime ? "" : " NOT-REALTIME: S/B > T, the link cannot keep up; sleep term clamped to 0"));
  return e;
}

std::vector<WnicEnergy> wnic_energy_all(const WnicProfile& p, std::uint64_t stream_bytes, double duration_s) {
  std::vector<WnicEnergy> out;
  for (double b : p.bandwidths_bps) out.push_back(wnic_energy(p, stream_bytes, duration_s, b));
  return out;
}

Measurement WnicEnergy::measurement() const {
  return {"energy_mJ_" + format_bandwidth(bandwidth_bps), energy_mJ, "mJ", provenance};
}

}  // namespace bap
