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

// What one decode reads and writes in memory, each access counted.
struct DecoderTraffic {
  std::uint64_t stream_bytes_read = 0;   // header, checksum pass, intra rows, float columns, coded payload
  std::uint64_t index_bytes_read = 0;    // index loads (BAP-Indexing)
  std::uint64_t table_bytes_read = 0;    // one entry per table lookup; adaptive-model entries per symbol
  std::uint64_t table_bytes_written = 0; // adaptive-model updates
  std::uint64_t other_bytes_read = 0;    // the previous row, per-column decoder state
  std::uint64_t other_bytes_written = 0;
  std::uint64_t bytes_written = 0;       // the decoded output
  std::string counted_by;                // "counting decoder codecs/mpeg4/decode_traffic.cpp"
};

struct BusBytes {
  std::uint64_t mw = 0, cm = 0, mg = 0;
  std::string counted_by;
};
// mw = compressed_bytes; cm = all reads + writes; mg = decoded_values × bytes_per_value.
// Throws UsageError when a count overflows 64 bits.
BusBytes bus_bytes(std::uint64_t compressed_bytes, const DecoderTraffic& traffic, std::uint64_t decoded_values,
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
