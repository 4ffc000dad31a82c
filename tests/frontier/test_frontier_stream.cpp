// run_frontier writes each clip's points as it finishes it: with keep_points off it holds none of them,
// and its files are the ones a run that keeps them writes; a writer given up before finish() leaves
// nothing behind.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bench/runner/frontier.h"
#include "reports/csv.h"
#include "reports/frontier.h"
#include "test_data.h"

using namespace bap;

TEST_CASE("frontier streamed a clip at a time (keep_points off): the same rows as a run that keeps them, none held") {
  const auto specs = bench::read_clip_manifest(test::data_dir());
  std::vector<bench::ClipSpec> two;
  for (const auto& s : specs)
    if (s.motion == "jog" || s.motion == "walk") two.push_back(s);
  REQUIRE(two.size() == 2);
  bench::FrontierOptions fo;
  fo.encode_reps = 1;
  fo.sample_poses = 0;
  fo.codecs = bench::parse_codec_list("mpeg4-fast:step=16,256,zfp:tolerance=8,512", "--codecs");
  fo.wnic = paper_wnic_profile();
  bench::RunnerOptions ro;
  ro.min_seconds = 0.001;
  ro.min_reps = 1;
  ro.warmup_min = 1;
  ro.max_seconds = 0.002;
  ro.rapl = false;
  bench::Runner runner(ro);
  const auto kept_dir = test::scratch_dir("frontier-kept"), streamed_dir = test::scratch_dir("frontier-streamed");
  const auto kept = bench::run_frontier(two, fo, runner, kept_dir, R"({"command":"kept"})");
  fo.keep_points = false;
  const auto streamed = bench::run_frontier(two, fo, runner, streamed_dir, R"({"command":"streamed"})");
  REQUIRE(kept.points.size() == 8);
  CHECK(streamed.points.empty());
  CHECK(streamed.table.empty());
  CHECK(streamed.point_count == 8);
  CHECK(streamed.clips_written == std::vector<std::string>{two[0].clip, two[1].clip});
  CHECK(streamed.codecs == std::set<std::string>{"mpeg4-fast", "zfp"});
  CHECK(streamed.pareto_max == kept.pareto_max);
  const auto a = report::read_csv(kept_dir / "frontier.csv"), b = report::read_csv(streamed_dir / "frontier.csv");
  CHECK(a.header() == b.header());
  REQUIRE(b.rows().size() == 8);
  for (std::size_t i = 0; i < 8; ++i)
    for (const char* col : {"clip", "codec", "settings", "bytes", "max_error_cm", "p99_cm", "vp_max_error_cm", "pareto_max",
                            "raw_float_bytes"})
      CHECK(a.at(i, col) == b.at(i, col));
  // The points in clip order, as the kept run has them.
  CHECK(b.at(0, "clip") == two[0].clip);
  CHECK(b.at(7, "clip") == two[1].clip);
  std::ifstream ka(kept_dir / "frontier_equal_error.csv"), sb(streamed_dir / "frontier_equal_error.csv");
  CHECK(std::string(std::istreambuf_iterator<char>(ka), {}) == std::string(std::istreambuf_iterator<char>(sb), {}));
  std::ifstream jf(streamed_dir / "frontier.json");
  const auto j = nlohmann::json::parse(jf);
  CHECK(j["points"].size() == 8);
  CHECK(j["equal_max_error"].size() == 2 * 2 * report::kEqualErrorLevelsCm.size());
  CHECK(j["meta"]["command"] == "streamed");
  CHECK(j["points"][5]["bytes"] == kept.points[5].bytes);
  // Nothing else in the folder: the temporaries are renamed or removed.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(streamed_dir)) {
    ++files;
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
  }
  CHECK(files == 3);
}

TEST_CASE("a FrontierWriter destroyed before finish() leaves no file and no temporary") {
  const auto dir = test::scratch_dir("frontier-writer-abandoned");
  {
    report::FrontierWriter w(dir);
    report::FrontierPoint p;
    p.clip = "c";
    p.codec = "x";
    p.bytes = 10;
    w.add({p}, {});
  }
  CHECK(std::filesystem::is_empty(dir));
}
