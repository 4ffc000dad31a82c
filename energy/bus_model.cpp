#include "energy/bus_model.h"

#include <fmt/format.h>

#include "base/error.h"
#include "energy/impl/profile_json.h"

namespace bap {
namespace {
std::uint64_t add(std::uint64_t a, std::uint64_t b) {
  std::uint64_t s = a + b;
  if (s < a) throw UsageError("bus model: byte count overflows 64 bits");
  return s;
}
}  // namespace

BusProfile load_bus_profile(const std::filesystem::path& file) {
  energy_impl::ProfileJson j(file, "bus");
  BusProfile p;
  p.name = j.text("name");
  p.citation = j.text_or("citation", "");
  p.notes = j.text_or("notes", "");
  p.mw_pJ_per_byte = j.number("mw_pJ_per_byte", true);
  p.cm_pJ_per_byte = j.number("cm_pJ_per_byte", true);
  p.mg_pJ_per_byte = j.number("mg_pJ_per_byte", true);
  return p;
}

BusBytes bus_bytes(std::uint64_t compressed_bytes, const DecodeTraffic& t, std::uint64_t decoded_values,
                   std::uint64_t bytes_per_value) {
  BusBytes b;
  b.mw = compressed_bytes;
  std::uint64_t cm = 0;
  for (std::uint64_t v : {t.stream_bytes_read, t.index_bytes_read, t.table_bytes_read, t.table_bytes_written,
                          t.state_bytes_read, t.state_bytes_written, t.output_bytes_written})
    cm = add(cm, v);
  b.cm = cm;
  b.counted_by = t.method;
  if (bytes_per_value != 0 && decoded_values > ~std::uint64_t{0} / bytes_per_value)
    throw UsageError("bus model: decoded byte count overflows 64 bits");
  b.mg = decoded_values * bytes_per_value;
  return b;
}

BusEnergy bus_energy(const BusBytes& bytes, const BusProfile& p) {
  BusEnergy e;
  e.bytes = bytes;
  e.mw_mJ = static_cast<double>(bytes.mw) * p.mw_pJ_per_byte * 1e-9;  // pJ → mJ
  e.cm_mJ = static_cast<double>(bytes.cm) * p.cm_pJ_per_byte * 1e-9;
  e.mg_mJ = static_cast<double>(bytes.mg) * p.mg_pJ_per_byte * 1e-9;
  e.total_mJ = e.mw_mJ + e.cm_mJ + e.mg_mJ;
  e.provenance = Provenance::modeled(fmt::format(
      "bus:sec5.3 profile={} BUS_mw={}B×{}pJ/B BUS_cm={}B×{}pJ/B BUS_mg={}B×{}pJ/B (BUS_cm bytes {})", p.name,
      bytes.mw, p.mw_pJ_per_byte, bytes.cm, p.cm_pJ_per_byte, bytes.mg, p.mg_pJ_per_byte,
      bytes.counted_by.empty() ? std::string("as given by the caller") : "counted by " + bytes.counted_by));
  return e;
}

std::vector<Measurement> BusEnergy::measurements() const {
  return {{"bus_mw_energy", mw_mJ, "mJ", provenance},
          {"bus_cm_energy", cm_mJ, "mJ", provenance},
          {"bus_mg_energy", mg_mJ, "mJ", provenance},
          {"bus_energy", total_mJ, "mJ", provenance}};
}

}  // namespace bap
