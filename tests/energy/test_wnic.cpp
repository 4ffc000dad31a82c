// WNIC model, eq. 10: E = E_R·S/B + E_S·(T − S/B).
#include <catch2/catch.hpp>

#include "base/error.h"
#include <fstream>
#include "energy/profiles.h"
#include "energy/wnic_model.h"
#include "tests/energy/energy_test_util.h"

using namespace bap;

TEST_CASE("WNIC eq. 10 against hand-computed values", "[wnic]") {
  WnicProfile p = paper_wnic_profile();
  // The paper's minimum BAP size for n = 136 frames at 120 fps: S = 9642 bytes, T = 136/120 s.
  const double T = 136.0 / 120.0;
  // 128 kbps: S/B = 9642·8 / 128000 = 0.602625 s;
  // E = 1425·0.602625 + 177·(1.1333… − 0.602625) = 858.740625 + 93.935375 = 952.676 mJ.
  WnicEnergy e = wnic_energy(p, 9642, T, 128000);
  CHECK(e.receive_s == Approx(0.602625));
  CHECK(e.realtime);
  CHECK(e.energy_mJ == Approx(952.676).epsilon(1e-6));
  // 1 Mbps: S/B = 0.077136 s; E = 1425·0.077136 + 177·1.0561973 = 109.9188 + 186.9469 = 296.8657 mJ.
  CHECK(wnic_energy(p, 9642, T, 1e6).energy_mJ == Approx(296.8657).epsilon(1e-5));
  // 4 Mbps: S/B = 0.019284 s; E = 27.4797 + 177·1.1140493 = 27.4797 + 197.1867 = 224.6664 mJ.
  CHECK(wnic_energy(p, 9642, T, 4e6).energy_mJ == Approx(224.6664).epsilon(1e-5));

  auto m = e.measurement();
  CHECK(m.name == "energy_mJ_128kbps");
  CHECK(m.unit == "mJ");
  CHECK(m.provenance.kind == Provenance::Kind::modeled);
  CHECK_THAT(m.provenance.detail, Catch::Contains("wnic:eq10") && Catch::Contains("E_R=1425mJ/s") &&
                                      Catch::Contains("E_S=177mJ/s") && Catch::Contains("B=128kbps"));
}

TEST_CASE("WNIC flags S/B > T: the link cannot keep up", "[wnic]") {
  WnicProfile p = paper_wnic_profile();
  // The raw 33,728 bytes at 128 kbps take 2.108 s, longer than the 1.1333 s clip.
  WnicEnergy e = wnic_energy(p, 33728, 136.0 / 120.0, 128000);
  CHECK_FALSE(e.realtime);
  CHECK(e.receive_s == Approx(2.108));
  CHECK(e.energy_mJ == Approx(1425 * 2.108));  // the sleep term is clamped to 0, not negative
  CHECK_THAT(e.provenance.detail, Catch::Contains("NOT-REALTIME"));
  CHECK(wnic_energy(p, 33728, 136.0 / 120.0, 1e6).realtime);
}

TEST_CASE("WNIC: raw floats of a real CMU clip outrun 128 kbps but not 1 Mbps", "[wnic][data]") {
  // energy/ knows nothing of motion: count the AMC frames (lines holding only a frame number) directly.
  std::ifstream amc(test::data_file("02_01.amc"));
  REQUIRE(amc);
  std::uint64_t frames = 0;
  for (std::string line; std::getline(amc, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty() && line.find_first_not_of("0123456789") == std::string::npos) ++frames;
  }
  REQUIRE(frames > 100);
  const double duration_s = static_cast<double>(frames) / 120.0;  // CMU AMC clips are 120 fps
  const std::uint64_t raw = 4 * 62 * frames;                      // 62 float DOF per frame
  auto all = wnic_energy_all(paper_wnic_profile(), raw, duration_s);
  REQUIRE(all.size() == 3);
  // 62 floats × 32 bits × 120 fps ≈ 238 kbps of raw data.
  CHECK_FALSE(all[0].realtime);
  CHECK(all[1].realtime);
  CHECK(all[2].realtime);
  for (const auto& e : all)
    CHECK(e.energy_mJ == Approx(1425 * e.receive_s + 177 * std::max(0.0, duration_s - e.receive_s)));
  // Faster links spend less time receiving, and E_R > E_S, so the energy falls.
  CHECK(all[1].energy_mJ > all[2].energy_mJ);
}

TEST_CASE("WNIC bandwidth labels use decimal prefixes", "[wnic]") {
  CHECK(format_bandwidth(128000) == "128kbps");
  CHECK(format_bandwidth(1e6) == "1Mbps");
  CHECK(format_bandwidth(4e6) == "4Mbps");
  CHECK(format_bandwidth(11e6) == "11Mbps");
  CHECK(format_bandwidth(1500) == "1.5kbps");
  CHECK_THROWS_AS(wnic_energy(paper_wnic_profile(), 10, 1.0, 0), UsageError);
  CHECK_THROWS_AS(wnic_energy(paper_wnic_profile(), 10, -1.0, 1e6), UsageError);
}

TEST_CASE("WNIC profiles load from files", "[wnic][profile]") {
  WnicProfile file = load_wnic_profile(find_energy_profile("wnic", "paper-eq10"));
  WnicProfile built = paper_wnic_profile();
  CHECK(file.receive_mW == built.receive_mW);
  CHECK(file.sleep_mW == built.sleep_mW);
  CHECK(file.bandwidths_bps == built.bandwidths_bps);
  CHECK(wnic_energy(file, 9642, 1.0, 128000).energy_mJ == wnic_energy(built, 9642, 1.0, 128000).energy_mJ);

  WnicProfile fn = load_wnic_profile(find_energy_profile("wnic", "feeney-nilsson-2001"));
  CHECK(fn.model == "linear");
  // 9642 bytes in ⌈9642/1500⌉ = 7 packets, T = 1 s at 1 Mbps (realtime):
  // 800·1 (idle throughout) + (0.42·9642 + 330·7)/1000 = 800 + 4.04964 + 2.31 = 806.35964 mJ.
  WnicEnergy e = wnic_energy(fn, 9642, 1.0, 1e6);
  CHECK(e.energy_mJ == Approx(806.35964));
  CHECK_THAT(e.provenance.detail, Catch::Contains("wnic:feeney-nilsson-2001") && Catch::Contains("packets=7"));
}

TEST_CASE("WNIC profile errors name the file and the field", "[wnic][profile]") {
  auto dir = test::scratch_dir("energy-wnic-bad");
  auto check = [&](const std::string& body, const std::string& expect) {
    auto f = dir / "p.json";
    test::write_text(f, body);
    try {
      load_wnic_profile(f);
      FAIL("no error for " << body);
    } catch (const InputError& e) {
      CHECK(e.file() == f.string());
      CHECK_THAT(std::string(e.what()), Catch::Contains(expect));
    }
  };
  check(R"({"kind":"wnic","name":"x","model":"eq10","receive_mW":-1,"sleep_mW":1,"bandwidths_bps":[1]})",
        "\"receive_mW\": must not be negative");
  check(R"({"kind":"wnic","name":"x","model":"eq10","sleep_mW":1,"bandwidths_bps":[1]})", "\"receive_mW\": missing");
  check(R"({"kind":"wnic","name":"x","model":"eq10","receive_mW":1,"sleep_mW":1,"bandwidths_bps":[]})",
        "\"bandwidths_bps\"");
  check(R"({"kind":"bus","name":"x"})", "expected \"wnic\"");
  check(R"({"kind":"wnic","name":"x","model":"eq11","receive_mW":1,"sleep_mW":1,"bandwidths_bps":[1]})", "eq11");
  check(R"({"kind":"wnic", "name": )", "not valid JSON");
  check(R"({"kind":"wnic","name":"x","model":"linear","receive_mW":1,"sleep_mW":1,"bandwidths_bps":[1],
           "per_byte_uJ":1,"per_packet_uJ":5})", "packet_payload_bytes");
}

TEST_CASE("Unknown profile names list the known ones", "[profile]") {
  auto names = list_energy_profiles("wnic");
  CHECK(std::find(names.begin(), names.end(), "paper-eq10") != names.end());
  CHECK(std::find(names.begin(), names.end(), "feeney-nilsson-2001") != names.end());
  try {
    find_energy_profile("wnic", "no-such-nic");
    FAIL("no error");
  } catch (const UsageError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("no-such-nic") && Catch::Contains("paper-eq10"));
  }
}
