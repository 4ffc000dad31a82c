// --length-unit for BVH input (every command that reads one), and `search` judging feasibility on
// the real file's bytes, as Table 2 does.
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "bench/runner/corpus.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/kinematics.h"
#include "test_data.h"
#include "tests/cli/cli_run.h"

using namespace bap;

namespace {

using Result = bap::test::CliResult;

Result run(const std::string& args) { return bap::test::run_bapbench(args, bap::test::Stderr::discarded); }

std::string data(const std::string& f) { return test::data_file(f).string(); }

// A short search on the BVH clip: every figure in cm comes from metres_per_unit.
nlohmann::json search_json(const std::string& extra) {
  const Result r = run("search " + data("131_01.bvh") + " --fps 33 --nd-step 40 --fdf-max 6 --f 0.6 --json " + extra);
  INFO(r.out);
  REQUIRE((r.code == 0 || r.code == 1));
  return nlohmann::json::parse(r.out);
}

}  // namespace

TEST_CASE("BVH length unit: metres against cm scales every cm figure by 100, the units unchanged", "[cli][units]") {
  const nlohmann::json cm = search_json("--length-unit cm");
  const nlohmann::json m = search_json("--length-unit m");
  const nlohmann::json f = search_json("--length-unit 0.01");  // metres per unit: the same as cm
  const auto& a = cm.contains("best") ? cm["best"] : cm["nearest"];
  const auto& b = m.contains("best") ? m["best"] : m["nearest"];
  REQUIRE(a["def_units"].get<double>() > 0);
  CHECK(b["def_units"].get<double>() == a["def_units"].get<double>());
  CHECK(a["def_cm"].get<double>() == Approx(a["def_units"].get<double>()).epsilon(1e-12));  // 1 unit = 1 cm
  CHECK(b["def_cm"].get<double>() == Approx(100 * a["def_cm"].get<double>()).epsilon(1e-12));
  CHECK(b["max_error_cm"].get<double>() == Approx(100 * a["max_error_cm"].get<double>()).epsilon(1e-12));
  CHECK((f.contains("best") ? f["best"] : f["nearest"])["def_cm"].get<double>() == a["def_cm"].get<double>());
}

TEST_CASE("BVH length unit at the library: FK positions in metres scale by 100 between m and cm", "[motion][units]") {
  ReadOptions in_m, in_cm, in_inch;
  in_m.bvh_length_unit = parse_length_unit("m");
  in_cm.bvh_length_unit = parse_length_unit("cm");
  in_inch.bvh_length_unit = parse_length_unit("inch");
  const Motion mm = read_bvh(test::data_file("131_01.bvh"), in_m);
  const Motion mc = read_bvh(test::data_file("131_01.bvh"), in_cm);
  const Motion mi = read_bvh(test::data_file("131_01.bvh"), in_inch);
  const Motion assumed = read_bvh(test::data_file("131_01.bvh"));
  CHECK(mm.skeleton.metres_per_unit == 1.0);
  CHECK(mc.skeleton.metres_per_unit == 0.01);
  CHECK(mi.skeleton.metres_per_unit == 0.0254);
  CHECK(assumed.skeleton.metres_per_unit == Approx(0.0254 / 0.45));
  CHECK(mc.skeleton.unit_origin == Skeleton::UnitOrigin::stated);
  CHECK(assumed.skeleton.unit_origin == Skeleton::UnitOrigin::assumed);
  const JointPositions pm = ForwardKinematics(mm.skeleton).positions(mm.X) * mm.skeleton.metres_per_unit;
  const JointPositions pc = ForwardKinematics(mc.skeleton).positions(mc.X) * mc.skeleton.metres_per_unit;
  REQUIRE(pm.cwiseAbs().maxCoeff() > 0.1);
  CHECK(((pm - 100 * pc).cwiseAbs().maxCoeff()) < 1e-9 * pm.cwiseAbs().maxCoeff());
  // An ASF states its own unit: `file`.
  CHECK(read_motion(test::data_file("02_03.amc")).skeleton.unit_origin == Skeleton::UnitOrigin::file);
}

TEST_CASE("info says whether a BVH's unit was assumed or stated", "[cli][units]") {
  const Result assumed = run("info " + data("131_01.bvh"));
  REQUIRE(assumed.code == 0);
  CHECK(assumed.out.find("units     length inch/0.45 = 0.056444 m (assumed: BVH stores no unit") != std::string::npos);
  const Result stated = run("info " + data("131_01.bvh") + " --length-unit cm");
  REQUIRE(stated.code == 0);
  CHECK(stated.out.find("units     length cm = 0.010000 m (stated by --length-unit)") != std::string::npos);
  const Result asf = run("info " + data("02_03.amc"));
  CHECK(asf.out.find("(from the ASF's :units length 0.45)") != std::string::npos);
}

TEST_CASE("bad --length-unit values and a unit for an ASF are usage errors", "[cli][units]") {
  for (const char* bad : {"0", "-1", "nan", "inf", "1e999", "feet", "cm2", "' 1'", "''"}) {
    INFO(bad);
    CHECK(run(std::string("info ") + data("131_01.bvh") + " --length-unit " + bad).code == 2);
  }
  CHECK_THROWS_AS(parse_length_unit("0x1p-3x"), UsageError);
  CHECK(parse_length_unit("0.001").metres_per_unit == 0.001);
  // An AMC's unit is its ASF's: the option would change nothing.
  CHECK(run("info " + data("02_03.amc") + " --length-unit cm").code == 2);
  CHECK(run("decode " + data("02.asf") + " --skeleton " + data("02.asf") + " --length-unit cm -o y.amc").code == 2);
  // tables and frontier take it too; data/clips.csv lists no BVH, so there it changes nothing: exit 2 before any work.
  auto dir = test::scratch_dir("cli-length-unit");
  CHECK(run("tables --data " + test::data_dir().string() + " --length-unit m --out " + (dir / "t").string()).code == 2);
  CHECK(run("frontier --data " + test::data_dir().string() + " --length-unit m --out " + (dir / "f").string()).code == 2);
  CHECK(run("tables --length-unit feet --out " + (dir / "t").string()).code == 2);
  // A corpus without BVH clips: the same.
  std::vector<bench::ClipSpec> amc_only = bench::read_clip_manifest(test::data_dir());
  std::erase_if(amc_only, [](const auto& s) { return s.bvh(); });
  CHECK_THROWS_AS(bench::apply_length_unit(amc_only, parse_length_unit("m")), UsageError);
}

TEST_CASE("BVH length unit reaches the corpus readers (tables, frontier): BVH clips only", "[cli][units]") {
  // data/clips.csv (AMC only) plus data/131_01.bvh, as discovery would list it.
  std::vector<bench::ClipSpec> specs = bench::read_clip_manifest(test::data_dir());
  bench::ClipSpec bvh_spec;
  bvh_spec.clip = bvh_spec.motion = "131_01-bvh";
  bvh_spec.path = "131_01.bvh";
  bvh_spec.file = test::data_file("131_01.bvh");
  specs.push_back(bvh_spec);
  bench::apply_length_unit(specs, parse_length_unit("m"));
  bool bvh = false;
  for (const auto& s : specs) {
    INFO(s.clip);
    const Motion m = bench::read_clip(s);
    if (s.bvh()) {
      bvh = true;
      CHECK(m.skeleton.metres_per_unit == 1.0);
    } else {
      CHECK(m.skeleton.metres_per_unit == Approx(0.0254 / 0.45));
    }
  }
  CHECK(bvh);
}

TEST_CASE("search: feasible means the real file fits the byte budget", "[cli][search]") {
  auto dir = test::scratch_dir("cli-search-budget");
  const std::string clip = data("02_03.amc");
  const std::string grid = " --fps 33 --nd-step 20 --fdf-max 8 --json";
  // The smallest file the grid holds, from the grid itself.
  const Result all = run("search " + clip + grid + " --f 0.9");
  REQUIRE(all.code == 0);
  const nlohmann::json a = nlohmann::json::parse(all.out);
  run("search " + clip + " --fps 33 --nd-step 20 --fdf-max 8 --f 0.9 -o " + (dir / "grid.csv").string());
  std::size_t smallest = SIZE_MAX;
  {
    const std::string csv = read_text_file(dir / "grid.csv", 1 << 22);
    std::size_t pos = csv.find('\n') + 1;
    while (pos < csv.size()) {
      std::size_t comma = pos;
      for (int k = 0; k < 5; ++k) comma = csv.find(',', comma) + 1;  // file_bytes is column 6
      smallest = std::min<std::size_t>(smallest, std::stoull(csv.substr(comma, csv.find(',', comma) - comma)));
      pos = csv.find('\n', pos) + 1;
      if (pos == 0) break;
    }
  }
  REQUIRE(smallest < SIZE_MAX);
  REQUIRE(a["best"]["file_bytes"].get<std::size_t>() <= a["budget_bytes"].get<std::size_t>());
  // One byte short of that file: T would fit by 63 bytes, the file does not, so nothing is feasible (exit 1).
  const Result tight = run("search " + clip + grid + " --budget-bytes " + std::to_string(smallest - 1));
  CHECK(tight.code == 1);
  const nlohmann::json t = nlohmann::json::parse(tight.out);
  CHECK(t["feasible"] == false);
  CHECK(t["nearest"]["size_bytes"].get<std::size_t>() < smallest - 1);
  // At exactly its size: feasible, and the file bapbench encode writes for that point has those bytes.
  const Result exact = run("search " + clip + grid + " --budget-bytes " + std::to_string(smallest));
  REQUIRE(exact.code == 0);
  const nlohmann::json e = nlohmann::json::parse(exact.out);
  const auto& best = e["best"];
  const std::string bai = (dir / "best.bai").string();
  REQUIRE(run("encode " + clip + " --fps 33 --codec bapindex --fdf " + std::to_string(best["fdf"].get<int>()) +
              " --nd " + std::to_string(best["nd"].get<int>()) + " --bits 8 -o " + bai)
              .code == 0);
  CHECK(std::filesystem::file_size(bai) == smallest);
  CHECK(std::filesystem::file_size(bai) <= e["budget_bytes"].get<std::size_t>());
  // --f gives ⌊f·4mn⌋ file bytes (48 frames × 62 dofs at 33 fps).
  CHECK(a["budget_bytes"].get<std::size_t>() == static_cast<std::size_t>(0.9 * 4 * 62 * 48));
  // --budget-bytes and --f together, or a zero budget, are usage errors.
  CHECK(run("search " + clip + grid + " --budget-bytes 5000 --f 0.5").code == 2);
  CHECK(run("search " + clip + grid + " --budget-bytes 0").code == 2);
}
