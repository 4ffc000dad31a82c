#pragma once
// ARM CPU identity: /proc/cpuinfo's MIDR fields (CPU implementer, part, variant, revision) decoded to a
// name ("0x41/0xd0c" = "ARM Neoverse N1"), and the libpfm4 core PMU that CPU's events live in.
// Parsing only: works on any architecture from a fixture's cpuinfo text.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bap {

struct ArmMidr {
  unsigned implementer = 0;  // MIDR_EL1[31:24]: 0x41 ARM, 0x51 Qualcomm, 0x61 Apple, 0xc0 Ampere, ...
  unsigned part = 0;         // [15:4]
  std::optional<unsigned> variant;   // [23:20], the rN of rNpM
  std::optional<unsigned> revision;  // [3:0], the pM
  // "ARM", "Qualcomm", ... or "implementer 0x7f" when the code is not in the table.
  std::string implementer_name() const;
  // "Neoverse N1", or empty when the part is not in the table.
  std::string part_name() const;
  // "ARM Neoverse N1", or "ARM part 0xd99" when the part is unknown.
  std::string name() const;
  // "0x41/0xd0c r3p1": the key merge and compare use, with the stepping.
  std::string code() const;
  // libpfm4's core PMU for this part ("arm_n1", "arm_v1", "arm_ac57"); empty where libpfm4 has none.
  std::string libpfm_pmu() const;
};

// The first processor's MIDR fields from /proc/cpuinfo text; empty when it has no "CPU implementer"
// and "CPU part" lines (x86, or a malformed file).
std::optional<ArmMidr> parse_arm_midr(std::string_view cpuinfo);
// Every processor's, in order (big.LITTLE phones list several parts); a processor without both lines is left out.
std::vector<ArmMidr> parse_arm_midrs(std::string_view cpuinfo);

// One name for the whole CPU: "ARM Neoverse N1", or for mixed cores, by count in order of first appearance,
// "ARM Cortex-A55 x4 + Cortex-A78 x3 + Cortex-X1 x1". Empty for an empty list.
std::string arm_cpu_name(const std::vector<ArmMidr>& cores);

}  // namespace bap
