#pragma once
// Energy of a wireless NIC receiving a stream (paper, eq. 10):  E = E_R·S/B + E_S·(T − S/B),
// with S the stream size in bits, B the bandwidth, T the clip's duration, E_R the receive power and
// E_S the sleep power. Bandwidths are in bits per second, with kbps = 1000 bit/s and Mbps = 10^6 bit/s.
// Profiles may add linear terms (Feeney & Nilsson 2001: m·bytes + b per packet) and a tail energy.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "energy/measurement.h"

namespace bap {

struct WnicProfile {
  std::string name;        // "paper-eq10"
  std::string model;       // "eq10" (E_R, E_S only) or "linear" (adds per-byte, per-packet, tail terms)
  std::string citation;
  double receive_mW = 0;   // E_R [mJ/s]
  double sleep_mW = 0;     // E_S [mJ/s]: the power when not receiving (sleep, or idle for cards that do not sleep)
  std::vector<double> bandwidths_bps;
  double per_byte_uJ = 0;            // linear: m
  double per_packet_uJ = 0;          // linear: b
  std::uint64_t packet_payload_bytes = 0;  // linear: bytes per packet (for ⌈S / payload⌉ packets)
  double tail_mJ = 0;                // a radio's tail energy after the transfer
};

// The paper's Table 1 parameters: E_R = 1425 mJ/s, E_S = 177 mJ/s, B ∈ {128 kbps, 1 Mbps, 4 Mbps}.
WnicProfile paper_wnic_profile();
// Reads a {"kind": "wnic", ...} profile file. Throws InputError naming the field.
WnicProfile load_wnic_profile(const std::filesystem::path& file);

// "128kbps", "1Mbps", "4Mbps", "1500bps" (decimal prefixes).
std::string format_bandwidth(double bits_per_second);

struct WnicEnergy {
  double bandwidth_bps = 0;
  std::uint64_t stream_bytes = 0;
  double receive_s = 0;    // S / B
  double duration_s = 0;   // T
  bool realtime = true;    // S/B <= T; false: the link cannot keep up and the sleep term is clamped to 0
  double energy_mJ = 0;
  Provenance provenance;   // modeled, with every parameter
  // "energy_mJ_128kbps" [mJ], modeled.
  Measurement measurement() const;
};

// Throws UsageError for a non-positive bandwidth or a negative/non-finite duration.
WnicEnergy wnic_energy(const WnicProfile& profile, std::uint64_t stream_bytes, double duration_s, double bandwidth_bps);
// One result per bandwidth of the profile.
std::vector<WnicEnergy> wnic_energy_all(const WnicProfile& profile, std::uint64_t stream_bytes, double duration_s);

}  // namespace bap
