// `frontier --shard K/N` and its merge: two shards of the reduced frontier equal one run in every
// deterministic column; merge refuses shards of other options or of another command; --keep-going.
#include "cluster_util.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "reports/merge.h"

using namespace bap;
namespace fs = std::filesystem;
using test::quote;

namespace {

// Three default clips, a few codecs, timing cut short: the checked columns don't depend on timing.
const std::string kOptions =
    " --reduced --fps 33 --clips jog,jump,forward-jump --codecs bapindex,mpeg4-fast,quant-xz,zfp --min-reps 1 --min-time 0"
    " --meters none --no-plots";

fs::path frontier(const fs::path& out, const std::string& extra = "", std::string options = kOptions) {
  test::Result r = test::run_bapbench("frontier --out " + quote(out.string()) + options + extra);
  INFO(r.out);
  REQUIRE(r.code == 0);
  return out;
}

}  // namespace

TEST_CASE("two frontier shards, merged, equal one run cell for cell in the deterministic columns", "[merge][frontier]") {
  // Made once per process: Catch2 enters the test case again for each SECTION.
  static const fs::path d = [] {
    const fs::path dir = test::scratch_dir("frontier-shards");
    frontier(dir / "one");
    for (int k = 1; k <= 2; ++k) frontier(dir / ("s" + std::to_string(k)), " --shard " + std::to_string(k) + "/2");
    return dir;
  }();
  const fs::path one = d / "one";
  for (int k = 1; k <= 2; ++k) {
    const fs::path s = d / ("s" + std::to_string(k));
    const auto mj = test::read_json(s / "machine.json");
    CHECK(mj["shard"]["k"] == k);
    CHECK(mj["shard"]["n"] == 2);
    CHECK(mj["corpus"]["clips"] == 3);
    CHECK(!mj["data"].empty());  // both shards hold clips, so the merge really interleaves them
    CHECK(mj["options"]["reduced"]["value"] == true);
    CHECK(mj["options"]["clips"]["value"] == "jog,jump,forward-jump");
    CHECK(mj["git_commit"] == test::read_json(one / "machine.json")["git_commit"]);
  }
  test::Result m = test::run_bapbench("merge " + quote((d / "m").string()) + " " + quote((d / "s2").string()) + " " +
                                      quote((d / "s1").string()));
  INFO(m.out);
  REQUIRE(m.code == 0);
  CHECK(m.out.find("frontier.csv, frontier.json, frontier_equal_error.csv") != std::string::npos);

  const test::FrontierCheck f = test::check_same_frontier(one, d / "m");
  CHECK(report::read_csv(one / "frontier.csv").rows().size() > 20);
  CHECK(f.cells > 1000);
  CHECK(f.pareto_true > 3);  // the flags compared are not all one value
  CHECK(f.pareto_false > 3);
  // frontier.json: the same points in the same order, and the merge noted in its meta.
  const auto ja = test::read_json(one / "frontier.json"), jb = test::read_json(d / "m" / "frontier.json");
  REQUIRE(ja["points"].size() == jb["points"].size());
  for (std::size_t i = 0; i < ja["points"].size(); ++i)
    for (const char* k : {"clip", "codec", "settings", "bytes", "max_error_cm", "def_cm", "pareto_max", "pareto_def"})
      CHECK(ja["points"][i][k] == jb["points"][i][k]);
  CHECK(ja["equal_max_error"] == jb["equal_max_error"]);
  CHECK(jb["meta"]["merged"]["shards"] == 2);
  // machine.json: the whole corpus's data, in corpus order.
  const auto ma = test::read_json(one / "machine.json"), mb = test::read_json(d / "m" / "machine.json");
  REQUIRE(ma["data"].size() == 3);
  REQUIRE(mb["data"].size() == 3);
  for (std::size_t i = 0; i < 3; ++i)
    for (const char* k : {"clip", "path", "xxh64", "asf_xxh64", "index"}) CHECK(ma["data"][i][k] == mb["data"][i][k]);
  CHECK(mb["shard"]["merged_from"] == 2);
  const std::string md = read_text_file(d / "m" / "summary.md", 1 << 22);
  CHECK(md.find("| 1/2 |") != std::string::npos);
  CHECK(md.find("| 2/2 |") != std::string::npos);
  for (const auto& e : ma["data"])
    CHECK(md.find("**" + e["clip"].get<std::string>() + "** (Pareto set on max error:") != std::string::npos);

  SECTION("merge refuses frontier shards of other options, naming the option") {
    std::string fewer = kOptions;
    const std::string codecs = "--codecs bapindex,mpeg4-fast,quant-xz,zfp";
    REQUIRE(fewer.find(codecs) != std::string::npos);
    fewer.replace(fewer.find(codecs), codecs.size(), "--codecs bapindex,mpeg4-fast");
    frontier(d / "x2", " --shard 2/2", fewer);
    test::Result r = test::run_bapbench("merge " + quote((d / "mx").string()) + " " + quote((d / "s1").string()) + " " +
                                        quote((d / "x2").string()));
    CHECK(r.code == 2);
    CHECK(r.out.find("options differ: codecs") != std::string::npos);
    CHECK_FALSE(fs::exists(d / "mx" / "machine.json"));
  }
  SECTION("merge refuses a tables shard among frontier shards") {
    test::Result t = test::run_bapbench("tables --shard 2/2 --out " + quote((d / "t2").string()) +
                                        " --clips jog,jump,forward-jump --no-native --no-frontier --max-nd-values 4 --min-reps 1"
                                        " --min-time 0 --meters none");
    INFO(t.out);
    REQUIRE(t.code == 0);
    test::Result r = test::run_bapbench("merge " + quote((d / "mt").string()) + " " + quote((d / "s1").string()) + " " +
                                        quote((d / "t2").string()));
    CHECK(r.code == 2);
    CHECK(r.out.find("by `bapbench frontier` and " + (d / "t2").string()) != std::string::npos);
    CHECK(r.out.find("by `bapbench tables`; merge the shards of one command") != std::string::npos);
  }
}

TEST_CASE("frontier --keep-going skips a file that fails to parse with one line, and records it", "[frontier][corpus]") {
  const fs::path d = test::cmu_layout("frontier-bad-file");
  fs::remove(d / "bvh/131_01.bvh");
  fs::remove(d / "subjects/131/131_01.amc");
  test::break_amc_frame2(d / "subjects/16/16_05.amc");
  const fs::path out = test::scratch_dir("frontier-bad-file-out");
  const std::string common = " --data " + quote(d.string()) +
                             " --reduced --codecs mpeg4-fast --min-reps 1 --min-time 0 --meters none --no-plots --out ";
  const std::string line = "bapbench: " + (d / "subjects/16/16_05.amc").string() + ":";

  test::Result stop = test::run_bapbench("frontier" + common + quote((out / "a").string()));
  INFO(stop.out);
  CHECK(stop.code == 3);
  CHECK(stop.out.find(line) != std::string::npos);
  CHECK_FALSE(fs::exists(out / "a" / "machine.json"));

  test::Result go = test::run_bapbench("frontier" + common + quote((out / "b").string()) + " --keep-going");
  INFO(go.out);
  REQUIRE(go.code == 0);
  // One line names the file and says it was skipped.
  std::size_t lines = 0;
  for (std::size_t p = 0; (p = go.out.find(line, p)) != std::string::npos; ++p) {
    ++lines;
    const std::string text = go.out.substr(p, go.out.find('\n', p) - p);
    CHECK(text.find("(skipped: --keep-going)") != std::string::npos);
  }
  CHECK(lines == 1);
  CHECK(go.out.find("skipped 1 files") != std::string::npos);
  const auto mj = test::read_json(out / "b" / "machine.json");
  REQUIRE(mj["skipped"].size() == 1);
  CHECK(mj["skipped"][0]["path"] == "subjects/16/16_05.amc");
  REQUIRE(mj["data"].size() == 1);
  CHECK(mj["data"][0]["clip"] == "02_03");
  const auto t = report::read_csv(out / "b" / "frontier.csv");
  REQUIRE(!t.rows().empty());
  for (std::size_t r = 0; r < t.rows().size(); ++r) CHECK(t.at(r, "clip") == "02_03");
}

namespace {

// Two frontier shards of the three default clips, run with --no-plots (kOptions); made once per process.
const fs::path& no_plot_shards() {
  static const fs::path d = [] {
    const fs::path dir = test::scratch_dir("frontier-shards-stream");
    for (int k = 1; k <= 2; ++k) frontier(dir / ("s" + std::to_string(k)), " --shard " + std::to_string(k) + "/2");
    return dir;
  }();
  return d;
}

std::vector<std::string> pictures_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".svg") out.push_back(e.path().filename().string());
  }
  return out;
}

}  // namespace

TEST_CASE("merge of shards run with --no-plots draws no pictures, nor does merge --no-plots", "[merge][frontier]") {
  const fs::path& d = no_plot_shards();
  for (int k = 1; k <= 2; ++k)
    REQUIRE(test::read_json(d / ("s" + std::to_string(k)) / "machine.json")["options"]["no-plots"]["value"] == true);
  const std::string shards = " " + quote((d / "s1").string()) + " " + quote((d / "s2").string());
  for (const std::string flag : {"", " --no-plots"}) {
    const fs::path out = d / (flag.empty() ? "m-default" : "m-no-plots");
    test::Result m = test::run_bapbench("merge" + flag + " " + quote(out.string()) + shards);
    INFO(m.out);
    REQUIRE(m.code == 0);
    CHECK(m.out.find(", 0 pictures, summary.md") != std::string::npos);
    CHECK(pictures_in(out).empty());
    CHECK(report::read_csv(out / "frontier.csv").rows().size() > 20);  // the merge itself happened
    const std::string md = read_text_file(out / "summary.md", 1 << 22);
    CHECK(md.find("![") == std::string::npos);
    // The merge's own --no-plots needs no excuse; without it, summary.md says why there are none.
    CHECK((md.find("No pictures: the shards ran with `--no-plots`.") != std::string::npos) == flag.empty());
  }
}

TEST_CASE("the streamed frontier merge writes the bytes of the in-memory merge of the same shards", "[merge][frontier]") {
  const fs::path& d = no_plot_shards();
  const fs::path out = d / "m-ref";
  test::Result m = test::run_bapbench("merge " + quote(out.string()) + " " + quote((d / "s2").string()) + " " +
                                      quote((d / "s1").string()));
  INFO(m.out);
  REQUIRE(m.code == 0);
  // The corpus order, from the merged machine.json.
  std::map<std::string, std::size_t> index;
  const nlohmann::json mj = test::read_json(out / "machine.json");
  for (const auto& e : mj["data"]) index[e["clip"].get<std::string>()] = e["index"].get<std::size_t>();
  REQUIRE(index.size() == 3);
  const std::vector<fs::path> parts = {d / "s1", d / "s2"};
  auto files = [&](const char* name) {
    std::vector<fs::path> f;
    for (const auto& p : parts) f.push_back(p / name);
    return f;
  };
  // CSVs: the whole tables held in memory and sorted (report::merge_rows_by_clip), written as CsvTable writes.
  for (const char* name : {"frontier.csv", "frontier_equal_error.csv"}) {
    INFO(name);
    const std::string ref = report::merge_rows_by_clip(files(name), index).to_string();
    CHECK(std::count(ref.begin(), ref.end(), '\n') > 10);
    CHECK(read_text_file(out / name, 1 << 26) == ref);
  }
  // frontier.json: every shard parsed, per-clip arrays stable-sorted by clip, meta the first's plus
  // the merge's note, dumped whole with indent 1 (what merge wrote before it streamed).
  std::vector<nlohmann::json> docs;
  for (const auto& f : files("frontier.json")) docs.push_back(test::read_json(f));
  nlohmann::json ref = nlohmann::json::object();
  for (const char* key : {"points", "equal_max_error"}) {
    std::vector<std::pair<std::size_t, nlohmann::json>> rows;
    for (const auto& doc : docs)
      for (const auto& e : doc[key]) rows.push_back({index.at(e["clip"].get<std::string>()), e});
    std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    ref[key] = nlohmann::json::array();
    for (const auto& r : rows) ref[key].push_back(r.second);
  }
  REQUIRE(ref["points"].size() > 20);
  const nlohmann::json merged = test::read_json(out / "frontier.json");
  ref["meta"] = docs.front()["meta"];
  ref["meta"]["merged"] = merged["meta"]["merged"];
  CHECK(merged["meta"]["merged"]["shards"] == 2);
  CHECK(read_text_file(out / "frontier.json", 1 << 26) == ref.dump(1) + "\n");
  // Few clips: summary.md keeps each clip's equal-error table.
  const std::string md = read_text_file(out / "summary.md", 1 << 22);
  for (const auto& [clip, i] : index) CHECK(md.find("**" + clip + "** (Pareto set on max error:") != std::string::npos);
}

TEST_CASE("summary.md of a merged frontier of many clips gives the counts, not every clip's table", "[merge][frontier]") {
  report::MergedFrontier fr;
  for (std::size_t i = 0; i <= report::kMergeListedClips; ++i) fr.clips.push_back(fmt::format("{:02}_01", i));
  fr.point_count = 420;
  fr.pareto_count = 63;
  fr.cell_count = 168;
  fr.codec_points = {{"mpeg4-fast", 210}, {"zfp", 210}};
  fr.rates = {33};
  fr.corpus = true;
  const std::string md = report::merged_frontier_markdown(fr, {}, "The frontier of every clip");
  CHECK(md.find("21 clips at 33 fps: 420 points, 63 of them on their clip's Pareto set on max error") != std::string::npos);
  CHECK(md.find("mpeg4-fast (210), zfp (210)") != std::string::npos);
  CHECK(md.find("168 cells") != std::string::npos);
  CHECK(md.find("`frontier.csv` has every point") != std::string::npos);
  CHECK(md.find("`corpus.md`") != std::string::npos);
  CHECK(md.find("Pareto set on max error:") == std::string::npos);  // no per-clip table
  CHECK(md.find("| codec |") == std::string::npos);
  fr.corpus = false;  // no corpus.md written: none named
  CHECK(report::merged_frontier_markdown(fr, {}, "x").find("corpus.md") == std::string::npos);
}
