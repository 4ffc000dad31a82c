#pragma once
// The ARM core PMU as libpfm4 knows it: which of its tables (arm_n1, arm_v1, arm_v2, arm_ac57, ...) fits
// this CPU's MIDR, whether this libpfm4 build has that table and detected it, and the PMUv3 event names
// bapbench asks for there (CPU_CYCLES, INST_RETIRED; the generic perf cycles/instructions work everywhere).
#include <string>
#include <vector>

#include "energy/cpu_identity.h"

namespace bap {

struct ArmPmuStatus {
  std::string cpu;        // "ARM Neoverse N1 (0x41/0xd0c r3p1)"
  std::string part;       // "Neoverse N1", or "0x41/0xd99" when the part is not in the table
  std::string pmu;        // libpfm4's name, "arm_n1"; empty where libpfm4 has no table for the part
  bool in_libpfm = false; // this libpfm4 build has the table
  bool present = false;   // and detected this PMU on the machine it runs on
  std::vector<std::string> events;  // "arm_n1::CPU_CYCLES", "arm_n1::INST_RETIRED" (when present)
  std::string why;        // set when !present
};

// One status per distinct part (big.LITTLE phones have several).
std::vector<ArmPmuStatus> arm_pmu_status(const std::vector<ArmMidr>& cores);

}  // namespace bap
