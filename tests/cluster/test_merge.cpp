// bapbench merge: shards back into one run, distributions across motions, and every refusal.
#include <algorithm>
#include <functional>

#include "cluster_util.h"
#include "reports/distribution.h"

using namespace bap;
namespace fs = std::filesystem;
using test::quote;

namespace {

void edit_json(const fs::path& p, const std::function<void(nlohmann::json&)>& f) {
  auto j = test::read_json(p);
  f(j);
  std::ofstream(p) << j.dump(2);
}

void copy_tree(const fs::path& a, const fs::path& b) {
  fs::remove_all(b);
  fs::copy(a, b, fs::copy_options::recursive);
}

}  // namespace

TEST_CASE("percentiles interpolate between order statistics (numpy's default)", "[merge][distribution]") {
  report::Spread s = report::spread_of({11, 1, 10, 2, 9, 3, 8, 4, 7, 5, 6});
  CHECK(s.n == 11);
  CHECK(s.p10 == Approx(2));
  CHECK(s.median == Approx(6));
  CHECK(s.p90 == Approx(10));
  CHECK(s.min == 1);
  CHECK(s.max == 11);
  report::Spread f = report::spread_of({4, 1, 3, 2});
  CHECK(f.p10 == Approx(1.3));  // h = 0.1·3 = 0.3 between 1 and 2
  CHECK(f.median == Approx(2.5));
  CHECK(f.p90 == Approx(3.7));
  CHECK(report::spread_of({}).n == 0);
  report::Spread one = report::spread_of({5});
  CHECK(one.p10 == 5);
  CHECK(one.p90 == 5);
}

TEST_CASE("two shards of the default tables, merged, equal one run in the deterministic columns", "[merge][slow]") {
  const fs::path d = test::scratch_dir("merge-default");
  const std::string opts = " --min-reps 1 --min-time 0 --meters none";  // timing only: the checked columns don't depend on it
  test::Result one = test::run_bapbench("tables --out " + quote((d / "one").string()) + opts);
  INFO(one.out);
  REQUIRE(one.code == 0);
  for (int k = 1; k <= 2; ++k) {
    test::Result s = test::run_bapbench("tables --shard " + std::to_string(k) + "/2 --out " +
                                        quote((d / ("s" + std::to_string(k))).string()) + opts);
    INFO(s.out);
    REQUIRE(s.code == 0);
    const auto mj = test::read_json(d / ("s" + std::to_string(k)) / "machine.json");
    CHECK(mj["shard"]["k"] == k);
    CHECK(mj["shard"]["n"] == 2);
    CHECK(!mj["data"].empty());  // both shards hold clips, so the merge really interleaves them
    CHECK(mj["corpus"]["clips"] == 5);
  }
  test::Result m = test::run_bapbench("merge " + quote((d / "m").string()) + " " + quote((d / "s2").string()) + " " +
                                      quote((d / "s1").string()));
  INFO(m.out);
  REQUIRE(m.code == 0);
  const std::size_t cells = test::check_same_deterministic(d / "one", d / "m");
  CHECK(cells > 1000);
  // The reduced frontier each shard ran into fps33/frontier/ merges too.
  const test::FrontierCheck f = test::check_same_frontier(d / "one" / "fps33" / "frontier", d / "m" / "fps33" / "frontier");
  CHECK(f.cells > 1000);
  CHECK(f.pareto_true > 0);

  // Distributions: one row per codec, metric and rate; the median of b = 8's size ratio recomputed here.
  REQUIRE(fs::exists(d / "m" / "distribution.csv"));
  REQUIRE(fs::exists(d / "m" / "distribution_values.csv"));
  const auto dist = report::read_csv(d / "m" / "distribution.csv");
  const auto t2 = report::read_csv(d / "one" / "fps33" / "table2.csv");
  std::vector<double> ratio;
  for (std::size_t r = 0; r < t2.rows().size(); ++r)
    ratio.push_back(std::stod(t2.at(r, "bai8_bytes")) / std::stod(t2.at(r, "raw_bytes")));
  std::sort(ratio.begin(), ratio.end());
  bool found = false;
  std::set<std::string> metrics;
  for (std::size_t r = 0; r < dist.rows().size(); ++r) {
    metrics.insert(dist.at(r, "metric"));
    if (dist.at(r, "folder") == "fps33" && dist.at(r, "codec") == "bai8" && dist.at(r, "metric") == "size_ratio") {
      found = true;
      CHECK(dist.at(r, "clips") == "5");
      CHECK(std::stod(dist.at(r, "median")) == Approx(ratio[2]).epsilon(1e-6));
      CHECK(std::stod(dist.at(r, "min")) == Approx(ratio[0]).epsilon(1e-6));
    }
  }
  CHECK(found);
  for (const char* metric : {"size_ratio", "def_cm", "max_error_cm", "decode_cost_over_mpeg4", "wnic_energy_over_mpeg4_128kbps"})
    CHECK(metrics.count(metric) == 1);
  // Decode energy has a row only where some clip has a figure (RAPL, or a CPU profile for this model).
  bool energy = false;
  for (std::size_t r = 0; r < t2.rows().size(); ++r) energy = energy || !t2.at(r, "bai8_decode_energy_uJ_per_frame").empty();
  CHECK(metrics.count("decode_energy_over_mpeg4") == (energy ? 1u : 0u));
  for (const char* folder : {"fps33", "native"})
    CHECK(fs::file_size(d / "m" / (std::string("distribution_") + folder + "_def_cm.png")) > 1000);
  const std::string md = read_text_file(d / "m" / "summary.md", 1 << 22);
  CHECK(md.find("| 1/2 |") != std::string::npos);
  CHECK(md.find("distribution_native_size_ratio.png") != std::string::npos);
}

TEST_CASE("merge refuses shards that do not belong together, naming the difference", "[merge][errors]") {
  // Made once per process: Catch2 enters the test case again for each SECTION.
  static const fs::path d = [] {
    const fs::path dir = test::scratch_dir("merge-refusals");
    const std::string opts = " --clips jog,walk,jump --no-native --max-nd-values 4 --min-reps 1 --min-time 0 --meters none";
    for (int k = 1; k <= 2; ++k) {
      test::Result s = test::run_bapbench("tables --shard " + std::to_string(k) + "/2 --out " +
                                          quote((dir / ("s" + std::to_string(k))).string()) + opts);
      INFO(s.out);
      REQUIRE(s.code == 0);
    }
    return dir;
  }();
  const std::string s1 = quote((d / "s1").string()), s2 = quote((d / "s2").string());
  auto merge = [&](const std::string& args) { return test::run_bapbench("merge " + quote((d / "out").string()) + " " + args); };
  {
    test::Result r = merge(s1 + " " + s2);
    INFO(r.out);
    REQUIRE(r.code == 0);
    // energy.json: every shard's cells, in corpus order (7 decode streams a clip: ClipStudy::decode_costs).
    const auto e = test::read_json(d / "out" / "fps33" / "energy.json");
    const auto data = test::read_json(d / "out" / "machine.json")["data"];
    REQUIRE(data.size() == 3);
    REQUIRE(e["cells"].size() == 21);
    for (std::size_t i = 0; i < 21; ++i) CHECK(e["cells"][i]["clip"] == data[i / 7]["clip"]);
    CHECK(e["what"] == test::read_json(d / "s1" / "fps33" / "energy.json")["what"]);
  }
  SECTION("samples.csv rows of every shard, in corpus order") {
    // The format of OWNERS.md, one row per repetition; written here so the test does not depend on
    // which meters this machine has.
    copy_tree(d / "s1", d / "y1");
    copy_tree(d / "s2", d / "y2");
    std::vector<std::string> order;
    const auto one = test::read_json(d / "out" / "machine.json");
    for (const auto& e : one["data"]) order.push_back(e["clip"]);
    REQUIRE(order.size() == 3);
    for (const char* y : {"y1", "y2"}) {
      const auto mj = test::read_json(d / y / "machine.json");
      std::string text = "clip,codec,measure,unit,meter,rep,value\n";
      for (auto it = mj["data"].rbegin(); it != mj["data"].rend(); ++it)  // reversed: the merge must sort
        for (int rep = 1; rep <= 2; ++rep)
          text += (*it)["clip"].get<std::string>() + ",mpeg4,decode_wall_ns_per_frame,ns,steady_clock," +
                  std::to_string(rep) + "," + std::to_string(100 * rep) + "\n";
      std::ofstream(d / y / "fps33" / "samples.csv") << text;
    }
    const fs::path out = d / "samples-out";
    test::Result r = test::run_bapbench("merge " + quote(out.string()) + " " + quote((d / "y2").string()) + " " +
                                        quote((d / "y1").string()));
    INFO(r.out);
    REQUIRE(r.code == 0);
    const auto t = report::read_csv(out / "fps33" / "samples.csv");
    REQUIRE(t.rows().size() == 6);
    for (std::size_t i = 0; i < 6; ++i) {
      CHECK(t.at(i, "clip") == order[i / 2]);
      CHECK(t.at(i, "rep") == std::to_string(i % 2 + 1));
    }
  }
  SECTION("another commit") {
    copy_tree(d / "s2", d / "x");
    edit_json(d / "x" / "machine.json", [](auto& j) { j["git_commit"] = "0123456789abcdef"; });
    test::Result r = merge(s1 + " " + quote((d / "x").string()));
    CHECK(r.code == 2);
    CHECK(r.out.find("commit differs") != std::string::npos);
    CHECK(r.out.find("0123456789abcdef") != std::string::npos);
  }
  SECTION("other options") {
    copy_tree(d / "s2", d / "x");
    edit_json(d / "x" / "machine.json", [](auto& j) { j["options"]["max_nd_values"] = 24; });
    test::Result r = merge(s1 + " " + quote((d / "x").string()));
    CHECK(r.code == 2);
    CHECK(r.out.find("options differ: max_nd_values is 4") != std::string::npos);
  }
  SECTION("other data") {
    copy_tree(d / "s2", d / "x");
    edit_json(d / "x" / "machine.json", [](auto& j) { j["corpus"]["fingerprint"] = "ffffffffffffffff"; });
    test::Result r = merge(s1 + " " + quote((d / "x").string()));
    CHECK(r.code == 2);
    CHECK(r.out.find("data differs") != std::string::npos);
  }
  SECTION("a missing shard, a doubled one") {
    test::Result r = merge(s1);
    CHECK(r.code == 2);
    CHECK(r.out.find("shards 2 of 2 are missing") != std::string::npos);
    copy_tree(d / "s1", d / "x");
    test::Result t = merge(s1 + " " + quote((d / "x").string()) + " " + s2);
    CHECK(t.code == 2);
    CHECK(t.out.find("shard 1/2 is given twice") != std::string::npos);
  }
  SECTION("an unfinished shard (no machine.json) is bad input") {
    copy_tree(d / "s2", d / "x");
    fs::remove(d / "x" / "machine.json");
    test::Result r = merge(s1 + " " + quote((d / "x").string()));
    CHECK(r.code == 3);
    CHECK(r.out.find("bapbench: " + (d / "x" / "machine.json").string() + ": missing") != std::string::npos);
    std::ofstream(d / "x" / "machine.json") << "{ not json";
    CHECK(merge(s1 + " " + quote((d / "x").string())).code == 3);
  }
  SECTION("one shard split across two CPU types is refused; two CPU types each complete are compared") {
    copy_tree(d / "s2", d / "x2");
    edit_json(d / "x2" / "machine.json", [](auto& j) { j["machine"]["cpu"]["model_name"] = "Other CPU 9000"; });
    test::Result r = merge(s1 + " " + quote((d / "x2").string()));
    CHECK(r.code == 2);
    CHECK(r.out.find("are missing on") != std::string::npos);
    copy_tree(d / "s1", d / "x1");
    edit_json(d / "x1" / "machine.json", [](auto& j) { j["machine"]["cpu"]["model_name"] = "Other CPU 9000"; });
    const fs::path cmp = d / "cmp";
    test::Result c = test::run_bapbench("merge " + quote(cmp.string()) + " " + s1 + " " + s2 + " " +
                                        quote((d / "x1").string()) + " " + quote((d / "x2").string()));
    INFO(c.out);
    REQUIRE(c.code == 0);
    CHECK(fs::exists(cmp / "compare.csv"));
    CHECK(fs::exists(cmp / "other-cpu-9000" / "fps33" / "table2.csv"));
    CHECK(fs::exists(cmp / "compare.json"));
    const auto t = report::read_csv(cmp / "compare.csv");
    REQUIRE(t.rows().size() > 0);
    std::set<std::string> clips;
    for (std::size_t i = 0; i < t.rows().size(); ++i) {
      CHECK(t.at(i, "run_b").find("other-cpu-9000") != std::string::npos);  // the second CPU against the first
      clips.insert(t.at(i, "clip"));
    }
    CHECK(clips.size() == 3);  // every clip of the merged runs, from both splits
  }
}
