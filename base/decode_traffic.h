#pragma once
// What one decode reads and writes in memory, counted by a codec's counting decoder (a separate,
// untimed copy of its decode loop): the bus model (energy/bus_model.h) turns these bytes into energy.
#include <cstdint>
#include <optional>
#include <string>

namespace bap {

struct DecodeTraffic {
  std::string method;                      // how it was counted, for the provenance label
  std::uint64_t frames = 0, values = 0;    // decoded
  std::uint64_t stream_bytes_read = 0;     // header fields, the checksum pass, intra rows, float columns, payload
  std::uint64_t index_bytes_read = 0;      // BAP-Indexing: bytes the index loads fetch (1, 2 or a 4-byte word per value)
  std::uint64_t table_bytes_read = 0;      // table entries / adaptive-model entries read
  std::uint64_t table_bytes_written = 0;   // adaptive-model entries written (resets, updates, halvings)
  std::uint64_t state_bytes_read = 0;      // the previous row, per-column decoder state
  std::uint64_t state_bytes_written = 0;
  std::uint64_t output_bytes_written = 0;  // the decoded floats
  std::uint64_t symbols = 0;               // entropy-coded symbols decoded (MPEG-4)
  std::uint64_t search_steps = 0;          // model entries compared while searching for those symbols
  std::uint64_t alphabet_sum = 0;          // Σ over those symbols of their model's alphabet size (escape included)

  std::uint64_t bytes_read() const { return stream_bytes_read + index_bytes_read + table_bytes_read + state_bytes_read; }
  std::uint64_t bytes_written() const { return table_bytes_written + state_bytes_written + output_bytes_written; }
  // A count per decoded frame, per decoded value, or per entropy-coded symbol (none when none was coded).
  double per_frame(std::uint64_t count) const { return static_cast<double>(count) / static_cast<double>(frames ? frames : 1); }
  double per_value(std::uint64_t count) const { return static_cast<double>(count) / static_cast<double>(values ? values : 1); }
  std::optional<double> per_symbol(std::uint64_t count) const {
    if (symbols == 0) return std::nullopt;
    return static_cast<double>(count) / static_cast<double>(symbols);
  }
};

}  // namespace bap
