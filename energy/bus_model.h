#pragma once
// The paper's bus model (sec. 5.3): decoding moves bytes over three buses, and each byte costs energy.
//   BUS_mw: NIC buffer → memory, the compressed stream;
//   BUS_cm: CPU ↔ memory during decoding, what the decoder reads (stream, tables) and writes;
//   BUS_mg: memory → GPU, the decoded floats.
// The byte counts come from the caller: what a counting decoder (codecs/*/decode_traffic.*) saw one
// decode read and write, each access counted at its width; `counted_by` says which. The energy per
// byte is a documented profile parameter.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "base/decode_traffic.h"
#include "energy/measurement.h"

namespace bap {

struct BusProfile {
  std::string name;
  std::string citation;
  std::string notes;
  double mw_pJ_per_byte = 0;
  double cm_pJ_per_byte = 0;
  double mg_pJ_per_byte = 0;
};
// Reads a {"kind": "bus", ...} profile file. Throws InputError naming the field.
BusProfile load_bus_profile(const std::filesystem::path& file);

struct BusBytes {
  std::uint64_t mw = 0, cm = 0, mg = 0;
  std::string counted_by;
};
// mw = compressed_bytes; cm = all reads + writes; mg = decoded_values × bytes_per_value.
// Throws UsageError when a count overflows 64 bits.
BusBytes bus_bytes(std::uint64_t compressed_bytes, const DecodeTraffic& traffic, std::uint64_t decoded_values,
                   std::uint64_t bytes_per_value = 4);

struct BusEnergy {
  BusBytes bytes;
  double mw_mJ = 0, cm_mJ = 0, mg_mJ = 0, total_mJ = 0;
  Provenance provenance;  // modeled, with the profile's parameters
  // bus_mw_energy, bus_cm_energy, bus_mg_energy, bus_energy [mJ], each modeled.
  std::vector<Measurement> measurements() const;
};
BusEnergy bus_energy(const BusBytes& bytes, const BusProfile& profile);

}  // namespace bap
