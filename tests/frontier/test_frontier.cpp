// The frontier: Pareto marking and the equal-error interpolation on hand-made points (corner cases
// real data lacks), then a real reduced sweep of the jog clip written to CSV/JSON and plotted.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <nlohmann/json.hpp>

#include "bench/runner/frontier.h"
#include "codecs/codec.h"
#include "reports/csv.h"
#include "reports/frontier.h"
#include "test_data.h"

using namespace bap;
using report::FrontierPoint;

namespace {
FrontierPoint pt(const std::string& codec, std::size_t bytes, double max_cm, double def_cm, const std::string& s = "") {
  FrontierPoint p;
  p.clip = "c";
  p.codec = codec;
  p.bytes = bytes;
  p.max_error_cm = max_cm;
  p.def_cm = def_cm;
  p.settings = s.empty() ? std::to_string(bytes) : s;
  return p;
}
}  // namespace

TEST_CASE("mark_pareto: a point is on the set unless another has no more bytes and no more error, one strictly") {
  std::vector<FrontierPoint> v = {pt("a", 100, 1.0, 5.0), pt("a", 200, 0.5, 6.0), pt("b", 150, 1.0, 4.0),
                                  pt("b", 100, 1.0, 5.0), pt("c", 300, 0.5, 7.0)};
  report::mark_pareto(v);
  CHECK(v[0].pareto_max);   // ties with v[3] on both: neither dominates
  CHECK(v[3].pareto_max);
  CHECK(v[1].pareto_max);   // the only one at 0.5 cm with 200 B
  CHECK_FALSE(v[2].pareto_max);  // 150 B at 1 cm: beaten by 100 B at 1 cm
  CHECK_FALSE(v[4].pareto_max);  // 300 B at 0.5 cm: beaten by 200 B at 0.5 cm
  CHECK(v[2].pareto_def);   // DEF 4 is the lowest
  CHECK_FALSE(v[1].pareto_def);  // 200 B, DEF 6: beaten by 150 B, DEF 4
  // Another clip never competes.
  v.push_back(pt("a", 10, 0.1, 0.1));
  v.back().clip = "other";
  report::mark_pareto(v);
  CHECK(v[0].pareto_max);
}

TEST_CASE("equal_error_table interpolates log-log inside the codec's range and says why outside it") {
  // 1000 B at 0.01 cm and 100 B at 1 cm: a straight line in log–log, so 0.1 cm gives √(1000·100) B.
  std::vector<FrontierPoint> v = {pt("a", 1000, 0.01, 0, "s1"), pt("a", 100, 1.0, 0, "s3"),
                                  pt("a", 2000, 0.05, 0, "dominated")};
  const auto t = report::equal_error_table(v, {0.001, 0.01, 0.1, 1.0, 5.0});
  REQUIRE(t.size() == 5);
  CHECK_FALSE(t[0].bytes);
  CHECK(t[0].note.find("below") != std::string::npos);
  REQUIRE(t[1].bytes);
  CHECK(*t[1].bytes == Approx(1000));
  REQUIRE(t[2].bytes);
  CHECK(*t[2].bytes == Approx(std::sqrt(1000.0 * 100.0)));
  CHECK(t[2].note.find("s1") != std::string::npos);
  CHECK(t[2].note.find("s3") != std::string::npos);
  REQUIRE(t[3].bytes);
  CHECK(*t[3].bytes == Approx(100));
  CHECK_FALSE(t[4].bytes);
  CHECK(t[4].note.find("above") != std::string::npos);
}

TEST_CASE("a reduced frontier of the jog clip: every codec's grid, consistent Pareto flags, CSV/JSON, pictures") {
  const auto specs = bench::read_clip_manifest(test::data_dir());
  std::vector<bench::ClipSpec> jog;
  for (const auto& s : specs)
    if (s.motion == "jog") jog.push_back(s);
  REQUIRE(jog.size() == 1);
  bench::FrontierOptions fo;
  fo.reduced = true;
  fo.encode_reps = 1;
  fo.codecs = bench::parse_codec_list("bapindex,mpeg4-fast,quant-xz,quant-rans,zfp", "--codecs");
  fo.wnic = paper_wnic_profile();
  fo.cpu = cpu_profile_from_tdp("test", 100, 10, 1e9);
  bench::RunnerOptions ro;
  ro.min_seconds = 0.001;
  ro.min_reps = 2;
  ro.warmup_min = 1;
  ro.max_seconds = std::max(ro.min_seconds, 0.05);
  ro.rapl = false;
  bench::Runner runner(ro);
  const auto dir = test::scratch_dir("frontier");
  const bool plots = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  const auto r = bench::run_frontier(jog, fo, runner, dir, "{}");
  std::size_t expected = 0;
  for (const auto& c : fo.codecs) expected += find_codec(c.name).frontier_grid(true).size();
  REQUIRE(r.points.size() == expected);

  std::set<std::string> on_front;
  for (const auto& p : r.points) {
    CHECK(p.bytes > 0);
    CHECK(p.max_error_cm >= p.p99_cm);
    CHECK(p.max_error_cm > 0);
    CHECK(p.decode_reps >= 2);
    CHECK(p.wnic.size() == 3);
    if (p.pareto_max) on_front.insert(p.codec);
    // every point off the set is dominated by one on it
    if (!p.pareto_max) {
      bool dominated = false;
      for (const auto& q : r.points)
        dominated = dominated || (q.pareto_max && q.bytes <= p.bytes && q.max_error_cm <= p.max_error_cm);
      CHECK(dominated);
    }
  }
  CHECK(on_front.size() >= 2);

  const report::CsvTable csv = report::read_csv(dir / "frontier.csv");
  REQUIRE(csv.rows().size() == r.points.size());
  for (const char* col : {"clip", "codec", "settings", "bytes", "max_error_cm", "def_cm", "p99_cm", "rms_cm",
                          "decode_cost_per_frame", "decode_cost_unit", "decode_cost_source", "decode_cycles_per_frame",
                          "decode_cycles_source", "wnic_energy_mJ_128kbps",
                          "wnic_energy_mJ_1Mbps", "wnic_energy_mJ_4Mbps", "decode_energy_mJ", "decode_energy_source",
                          "pareto_max", "pareto_def"})
    CHECK_NOTHROW(csv.column(col));
  for (std::size_t i = 0; i < csv.rows().size(); ++i) {
    const std::string pm = csv.at(i, "pareto_max");
    CHECK((pm == "true" || pm == "false"));
    CHECK(!csv.at(i, "decode_cycles_source").empty());
    // The cost names its meter: perf cycles where the PMU counts, else thread CPU time in ns; never the
    // TSC under a cycles name.
    const std::string unit = csv.at(i, "decode_cost_unit"), src = csv.at(i, "decode_cost_source");
    CHECK(!csv.at(i, "decode_cost_per_frame").empty());
    CHECK(((unit == "cycles" && src.find("perf:cycles") != std::string::npos) || (unit == "ns" && (src.find("task-clock") != std::string::npos || src.find("thread-cputime") != std::string::npos))));
    if (csv.at(i, "decode_cycles_per_frame").empty()) CHECK(csv.at(i, "decode_cycles_source").rfind("unavailable", 0) == 0);
    else CHECK(csv.at(i, "decode_cycles_source").find("tsc") == std::string::npos);
  }
  std::ifstream jf(dir / "frontier.json");
  const auto j = nlohmann::json::parse(jf);
  CHECK(j["points"].size() == r.points.size());
  CHECK(j["equal_max_error"].size() == fo.codecs.size() * report::kEqualErrorLevelsCm.size());
  // The table never extrapolates: a value lies between the codec's smallest and largest bytes.
  for (const auto& c : r.table) {
    if (!c.bytes) continue;
    std::size_t lo = SIZE_MAX, hi = 0;
    for (const auto& p : r.points)
      if (p.codec == c.codec) lo = std::min(lo, p.bytes), hi = std::max(hi, p.bytes);
    CHECK(*c.bytes >= static_cast<double>(lo) - 1e-9);
    CHECK(*c.bytes <= static_cast<double>(hi) + 1e-9);
  }
  if (plots) {
    const auto pics = bench::plot_frontier(dir, r.points, "testcommit");
    INFO(pics.failure);
    CHECK(pics.failure.empty());
    CHECK(pics.pictures.size() == 3);
    for (const auto& p : pics.pictures) CHECK(std::filesystem::file_size(dir / p) > 1000);
  }
}

TEST_CASE("a frontier whose stop predicate fires keeps the points measured and lists the ones skipped") {
  const auto specs = bench::read_clip_manifest(test::data_dir());
  std::vector<bench::ClipSpec> two;
  for (const auto& s : specs)
    if (s.motion == "jog" || s.motion == "walk") two.push_back(s);
  REQUIRE(two.size() == 2);
  bench::FrontierOptions fo;
  fo.reduced = true;
  fo.encode_reps = 1;
  fo.codecs = bench::parse_codec_list("mpeg4-fast", "--codecs");
  fo.wnic = paper_wnic_profile();
  int asked = 0;
  const std::size_t per_clip = find_codec("mpeg4-fast").frontier_grid(true).size();
  REQUIRE(per_clip >= 3);
  fo.stop = [&] { return ++asked > 3; };  // 1 clip check + 2 points, then stop
  bench::RunnerOptions ro;
  ro.min_seconds = 0.001;
  ro.min_reps = 2;
  ro.warmup_min = 1;
  ro.max_seconds = 0.01;
  ro.rapl = false;
  bench::Runner runner(ro);
  const auto dir = test::scratch_dir("frontier-stop");
  const auto r = bench::run_frontier(two, fo, runner, dir, R"({"command":"test"})");
  CHECK(r.points.size() == 2);
  CHECK(r.skipped_points.size() == per_clip - 2);
  REQUIRE(r.skipped_clips.size() == 1);
  CHECK(r.skipped_clips[0] == two[1].clip);
  CHECK(report::read_csv(dir / "frontier.csv").rows().size() == 2);
  std::ifstream jf(dir / "frontier.json");
  const auto j = nlohmann::json::parse(jf);
  CHECK(j["meta"]["command"] == "test");
  CHECK(j["meta"]["cut_short"]["skipped_clips"].size() == 1);
  CHECK(j["meta"]["cut_short"]["skipped_points"].size() == per_clip - 2);
}

TEST_CASE("codec lists with settings: each value checked, a sweep dimension replaced or added", "[frontier]") {
  const auto list = bench::parse_codec_list("quant-zstd:level=1,3,19,bounded-pack:max-error=0.1,1:block=8,16,zfp", "--codecs");
  REQUIRE(list.size() == 3);
  CHECK(list[0].text() == "quant-zstd:level=1,3,19");
  CHECK(list[1].text() == "bounded-pack:max-error=0.1,1:block=8,16");
  CHECK(list[2].settings.empty());
  // quant-zstd sweeps step; level is added as a dimension of its own.
  const auto zstd = list[0].grid(true);
  CHECK(zstd.size() == find_codec("quant-zstd").frontier_grid(true).size() * 3);
  for (const auto& o : zstd) CHECK((o.at("level") == "1" || o.at("level") == "3" || o.at("level") == "19"));
  // bounded-pack's max-error sweep is replaced: 2 bounds x 2 blocks.
  const auto bp = list[1].grid(false);
  CHECK(bp.size() == 4);
  CHECK(list[2].grid(true) == find_codec("zfp").frontier_grid(true));
  CHECK_THROWS_WITH(bench::parse_codec_list("quant-zstd,3", "--codecs"), Catch::Contains("unknown codec '3'"));
  CHECK_THROWS_WITH(bench::parse_codec_list("quant-zstd:level=0", "--codecs"),
                    Catch::Contains("quant-zstd: --level: '0' is out of range; allowed: an integer in 1..22"));
  CHECK_THROWS_WITH(bench::parse_codec_list("zfp,zfp", "--codecs"), Catch::Contains("listed twice"));
  CHECK_THROWS_WITH(bench::parse_codec_list("zfp:tolerance=1:tolerance=2", "--codecs"), Catch::Contains("given twice"));
}
