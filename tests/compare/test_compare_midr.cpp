// compare keys the CPU type on the ARM MIDR as well as the decoded name.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>

#include "reports/compare.h"
#include "test_data.h"

using namespace bap::report;
namespace fs = std::filesystem;

namespace {
void write_arm_run(const fs::path& dir, const std::string& midr_code) {
  fs::create_directories(dir / "fps33");
  nlohmann::json j;
  j["machine"] = {{"cpu", {{"model_name", "ARM Neoverse N1"}, {"vendor", "ARM"},
                           {"midr", {{"code", midr_code}, {"name", "ARM Neoverse N1"}}}}}};
  j["git_commit"] = "c1";
  j["data"] = nlohmann::json::array({{{"clip", "02_03"}, {"xxh64", "h"}, {"asf_xxh64", "a"}}});
  j["folders"] = nlohmann::json::array({"fps33"});
  std::ofstream s(dir / "fps33" / "samples.csv");
  s << "clip,codec,measure,unit,meter,rep,value\n";
  for (int i = 0; i < 12; ++i) s << "02_03,bai8,decode_cpu_ns_per_frame,ns,thread-cputime," << i << "," << 9 + 0.01 * i << "\n";
  std::ofstream(dir / "machine.json") << j.dump(2);
}

bool any_note(const Comparison& c, const std::string& part) {
  return std::any_of(c.notes.begin(), c.notes.end(), [&](const std::string& n) { return n.find(part) != std::string::npos; });
}
}  // namespace

TEST_CASE("compare: two Neoverse N1 steppings are different CPUs, the same stepping is one", "[compare][arm]") {
  const auto dir = bap::test::scratch_dir("compare-midr");
  write_arm_run(dir / "r3p1", "0x41/0xd0c r3p1 x80");
  write_arm_run(dir / "r3p1b", "0x41/0xd0c r3p1 x80");
  write_arm_run(dir / "r4p0", "0x41/0xd0c r4p0 x80");
  const Comparison same = compare_runs({dir / "r3p1", dir / "r3p1b"});
  CHECK_FALSE(any_note(same, "different CPUs"));
  const Comparison other = compare_runs({dir / "r3p1", dir / "r4p0"});
  CHECK(any_note(other, "different CPUs"));
  CHECK(any_note(other, "ARM Neoverse N1 (0x41/0xd0c r4p0 x80)"));
}
