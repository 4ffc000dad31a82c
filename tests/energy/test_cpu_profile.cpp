// CPU energy profile choice: matched to the CPU model, named, or none (then modeled CPU energy is unavailable).
#include <catch2/catch.hpp>

#include "base/error.h"
#include "energy/cpu_model.h"
#include "energy/profiles.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;

namespace {
void write_profile(const std::filesystem::path& dir, const std::string& name, const std::string& match) {
  test::write_text(dir / (name + ".json"),
                   R"({"kind":"cpu","name":")" + name + R"(","match":[)" + match +
                       R"(],"tdp_W":100,"cores":10,"base_hz":2e9})");
}
}  // namespace

TEST_CASE("CPU profile: the shipped profiles match their own CPUs only", "[cpu-model][profile]") {
  const auto dir = energy_profile_dir() / "cpu";
  auto epyc = choose_cpu_profile("AMD EPYC 9654 96-Core Processor", "", dir);
  REQUIRE(epyc.profile);
  CHECK(epyc.profile->name == "amd-epyc-9654-tdp");
  CHECK(epyc.profile->nJ_per_cycle == Approx(1.5625));
  CHECK_THAT(epyc.rule, Catch::Contains("EPYC 9654") && Catch::Contains("matched"));
  CHECK(choose_cpu_profile("AMD EPYC 9654P 96-Core Processor", "auto", dir).profile);
  auto skylake = choose_cpu_profile("Intel(R) Core(TM) i5-6500 CPU @ 3.20GHz", "", dir);
  REQUIRE(skylake.profile);
  CHECK(skylake.profile->name == "intel-core-i5-6500-tdp");

  // This project's VMs say only "AMD EPYC": no constant of another part is applied to them.
  for (const char* model : {"AMD EPYC", "AMD EPYC 96540 Processor", "AMD EPYC 7B13", "Intel(R) Core(TM) i5-6500T CPU", ""}) {
    auto none = choose_cpu_profile(model, "", dir);
    CHECK_FALSE(none.profile);
    CHECK_THAT(none.why_unavailable, Catch::StartsWith("no CPU energy profile for"));
  }
  CHECK_THAT(choose_cpu_profile("AMD EPYC", "", dir).why_unavailable, Catch::Contains("'AMD EPYC'"));

  // --cpu-profile NAME or FILE overrides the match, on any CPU.
  auto named = choose_cpu_profile("AMD EPYC", "amd-epyc-9654-tdp", dir);
  REQUIRE(named.profile);
  CHECK_THAT(named.rule, Catch::Contains("--cpu-profile amd-epyc-9654-tdp"));
  auto file = choose_cpu_profile("AMD EPYC", (dir / "intel-core-i5-6500-tdp.json").string(), dir);
  REQUIRE(file.profile);
  CHECK(file.profile->name == "intel-core-i5-6500-tdp");
  CHECK_THROWS_AS(choose_cpu_profile("AMD EPYC", "no-such-profile", dir), UsageError);
}

TEST_CASE("CPU profile: the longest match wins, a bad pattern is bad input", "[cpu-model][profile]") {
  auto dir = test::scratch_dir("energy-cpu-choice");
  write_profile(dir, "epyc-any", R"("EPYC")");
  write_profile(dir, "epyc-9654", R"("EPYC 9654\\b", "Genoa")");
  write_profile(dir, "zzz-no-match", R"("Xeon")");
  test::write_text(dir / "notes.txt", "not a profile");
  auto specific = choose_cpu_profile("AMD EPYC 9654 96-Core Processor", "", dir);
  REQUIRE(specific.profile);
  CHECK(specific.profile->name == "epyc-9654");
  auto generic = choose_cpu_profile("AMD EPYC 7763 64-Core Processor", "", dir);
  REQUIRE(generic.profile);
  CHECK(generic.profile->name == "epyc-any");
  CHECK(choose_cpu_profile("amd epyc 7763", "", dir).profile);  // case-insensitive
  CHECK_FALSE(choose_cpu_profile("Intel(R) Core(TM) i7", "", dir).profile);

  write_profile(dir, "broken", R"("EPYC (")");
  CHECK_THROWS_AS(choose_cpu_profile("AMD EPYC 7763", "", dir), InputError);
}
