// ARM CPU identity from /proc/cpuinfo's MIDR fields, on fixture trees (runs on any architecture).
#include <catch2/catch.hpp>

#include <fstream>

#include "energy/arm_pmu.h"
#include "energy/cpu_identity.h"
#include "energy/cpu_model.h"
#include "energy/machine.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;

TEST_CASE("cpu identity: a Neoverse N1's MIDR names the CPU in machine.json", "[energy][arm]") {
  const MachineInfo m = read_machine_info(test::energy_fixture("arm-neoverse-n1"));
  REQUIRE(m.arm_cores.size() == 4);
  CHECK(m.logical_cpus == 4);
  CHECK(m.vendor == "ARM");
  CHECK(m.model_name == "ARM Neoverse N1");
  const ArmMidr& c = m.arm_cores.front();
  CHECK(c.implementer == 0x41);
  CHECK(c.part == 0xd0c);
  CHECK(c.variant == 3u);
  CHECK(c.revision == 1u);
  CHECK(c.code() == "0x41/0xd0c r3p1");
  CHECK(c.libpfm_pmu() == "arm_n1");
  const auto j = m.to_json();
  CHECK(j["cpu"]["model_name"] == "ARM Neoverse N1");
  CHECK(j["cpu"]["midr"]["code"] == "0x41/0xd0c r3p1 x4");
  CHECK(j["cpu"]["midr"]["parts"][0]["part"] == "0xd0c");
  CHECK(j["cpu"]["midr"]["parts"][0]["libpfm_pmu"] == "arm_n1");
}

TEST_CASE("cpu identity: a big.LITTLE phone lists each part with its count", "[energy][arm]") {
  const MachineInfo m = read_machine_info(test::energy_fixture("phone"));
  REQUIRE(m.arm_cores.size() == 8);
  CHECK(m.model_name == "ARM Cortex-A55 x4 + Cortex-A78 x3 + Cortex-X1 x1");
  const auto j = m.to_json();
  CHECK(j["cpu"]["midr"]["code"] == "0x41/0xd05 r1p0 x4 + 0x41/0xd41 r1p0 x3 + 0x41/0xd44 r1p0 x1");
  CHECK(j["cpu"]["midr"]["parts"].size() == 3);
  CHECK(j["cpu"]["midr"]["parts"][2]["libpfm_pmu"].is_null());
}

TEST_CASE("cpu identity: x86 cpuinfo has no MIDR and keeps its model name", "[energy][arm]") {
  const MachineInfo m = read_machine_info(test::energy_fixture("machine"));
  CHECK(m.arm_cores.empty());
  CHECK(m.to_json()["cpu"]["midr"].is_null());
  CHECK(m.model_name.find("Intel") != std::string::npos);
}

TEST_CASE("cpu identity: unknown codes are named by number, malformed fields are not guessed", "[energy][arm]") {
  auto a = parse_arm_midr("processor : 0\nCPU implementer : 0x41\nCPU part : 0xd99\nCPU variant : 0x0\nCPU revision : 2\n");
  REQUIRE(a);
  CHECK(a->name() == "ARM part 0xd99");
  CHECK(a->libpfm_pmu().empty());
  auto b = parse_arm_midr("CPU implementer : 0x7f\nCPU part : 0x001\n");
  REQUIRE(b);
  CHECK(b->name() == "implementer 0x7f part 0x001");
  CHECK(b->code() == "0x7f/0x001");  // no variant/revision lines: no rNpM
  CHECK_FALSE(parse_arm_midr("CPU implementer : 0x41\nCPU part : zz\n"));
  CHECK_FALSE(parse_arm_midr("CPU implementer : 0x141\nCPU part : 0xd0c\n"));  // more than 8 bits
  CHECK_FALSE(parse_arm_midr("vendor_id : GenuineIntel\nmodel name : Intel\n"));
  auto q = parse_arm_midr("CPU implementer\t: 0x51\nCPU part\t: 0x804\nCPU variant\t: 0xd\nCPU revision\t: 14\n");
  REQUIRE(q);
  CHECK(q->name() == "Qualcomm Kryo 4xx Gold");
  CHECK(q->code() == "0x51/0x804 r13p14");
}

TEST_CASE("cpu identity: the decoded name is what the CPU energy profiles match", "[energy][arm]") {
  const MachineInfo m = read_machine_info(test::energy_fixture("arm-neoverse-n1"));
  auto dir = test::scratch_dir("energy-arm-profile");
  CpuProfileChoice none = choose_cpu_profile(m.model_name, "auto", dir);
  CHECK_FALSE(none.profile);
  CHECK(none.why_unavailable.find("ARM Neoverse N1") != std::string::npos);
  {
    std::ofstream f(dir / "ampere-altra-q80-30.json");
    f << R"({"kind": "cpu", "name": "ampere-altra-q80-30", "citation": "test", "match": ["Neoverse N1"],
             "tdp_W": 210, "cores": 80, "base_hz": 3.0e9})";
  }
  CpuProfileChoice hit = choose_cpu_profile(m.model_name, "auto", dir);
  REQUIRE(hit.profile);
  CHECK(hit.profile->name == "ampere-altra-q80-30");
}

TEST_CASE("cpu identity: the ARM PMU status says why its events are missing", "[energy][arm]") {
  const MachineInfo m = read_machine_info(test::energy_fixture("arm-neoverse-n1"));
  const auto st = arm_pmu_status(m.arm_cores);
  REQUIRE(st.size() == 1);
  CHECK(st[0].pmu == "arm_n1");
#if defined(__aarch64__)
  // An aarch64 libpfm4 has the table; whether it is present depends on the machine running the test.
  CHECK(st[0].in_libpfm);
#else
  CHECK_FALSE(st[0].present);
  CHECK(st[0].why.find("arm_n1") != std::string::npos);
#endif
  const auto phone = arm_pmu_status(read_machine_info(test::energy_fixture("phone")).arm_cores);
  REQUIRE(phone.size() == 3);
  CHECK(phone[0].part == "Cortex-A55");
  CHECK(phone[0].why.find("no core PMU table") != std::string::npos);
}
