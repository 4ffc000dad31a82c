// Corpus discovery, --keep-going and --shard K/N.
#include <algorithm>
#include <map>

#include "bench/runner/corpus.h"
#include "cluster_util.h"
#include "base/error.h"

using namespace bap;
namespace fs = std::filesystem;

using test::cmu_layout;

TEST_CASE("discovery: --data finds a CMU-layout folder recursively: AMC with the ASF beside it, and BVH", "[corpus]") {
  const fs::path d = cmu_layout("corpus-cmu");
  bench::Corpus c = bench::discover_corpus(d);
  CHECK(c.source == "discovered");
  REQUIRE(c.clips.size() == 4);
  // Sorted by relative path; labels from file names, and 131_01 is there twice (AMC and BVH).
  CHECK(c.clips[0].path == "bvh/131_01.bvh");
  CHECK(c.clips[0].motion == "131_01-bvh");
  CHECK(c.clips[0].asf.empty());
  CHECK(c.clips[1].path == "subjects/02/02_03.amc");
  CHECK(c.clips[1].motion == "02_03");
  CHECK(c.clips[1].asf == d / "subjects/02/02.asf");
  CHECK(c.clips[1].source_fps == 120);
  CHECK(c.clips[2].path == "subjects/131/131_01.amc");
  CHECK(c.clips[2].motion == "131_01-amc");
  CHECK(c.clips[3].motion == "16_05");
  // Both readers behind one call: the BVH keeps its own rate, the AMC gets its ASF.
  Motion bvh = bench::read_clip(c.clips[0]);
  Motion amc = bench::read_clip(c.clips[1]);
  CHECK(bvh.fps == 120);
  CHECK(bvh.frames() > 100);
  CHECK(amc.dofs() == 62);
  CHECK(amc.frames() == 173);
  CHECK(bench::corpus_fingerprint(c) == bench::corpus_fingerprint(bench::discover_corpus(d)));
}

TEST_CASE("the shared corpus (cmu/ and cmu-bvh/) is found whole, every file once", "[corpus]") {
  const fs::path shared = test::shared_data_dir();
  bench::Corpus c = bench::discover_corpus(shared);
  std::size_t amc = 0, bvh = 0;
  for (const auto& e : fs::recursive_directory_iterator(shared)) {
    amc += e.path().extension() == ".amc";
    bvh += e.path().extension() == ".bvh";
  }
  REQUIRE(amc + bvh > 0);
  CHECK(c.clips.size() == amc + bvh);
  std::set<std::string> motions;
  for (const auto& s : c.clips) motions.insert(s.motion);
  CHECK(motions.size() == c.clips.size());  // unique labels: they name the fig*_<motion>.csv files
  CHECK(motions.count("131_01-amc") == 1);
  CHECK(motions.count("131_01-bvh") == 1);
  CHECK(motions.count("02_03") == 1);
}

TEST_CASE("an AMC without its ASF is an error naming it, or a skipped file with keep_going", "[corpus]") {
  const fs::path d = cmu_layout("corpus-no-asf");
  fs::remove(d / "subjects/16/16.asf");
  try {
    (void)bench::discover_corpus(d);
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.file() == (d / "subjects/16/16_05.amc").string());
    CHECK(std::string(e.what()).find("16.asf") != std::string::npos);
  }
  bench::Corpus c = bench::discover_corpus(d, true);
  CHECK(c.clips.size() == 3);
  REQUIRE(c.skipped.size() == 1);
  CHECK(c.skipped[0].path == "subjects/16/16_05.amc");
}

TEST_CASE("tables --keep-going skips a file that fails to parse, says so in one line, and records it", "[corpus][cli]") {
  const fs::path d = cmu_layout("corpus-bad-file");
  fs::remove(d / "bvh/131_01.bvh");
  fs::remove(d / "subjects/131/131_01.amc");
  test::break_amc_frame2(d / "subjects/16/16_05.amc");
  const std::string common = " --data " + test::quote(d.string()) +
                             " --no-native --min-reps 1 --min-time 0 --max-nd-values 4 --meters none --out ";
  const fs::path out = test::scratch_dir("corpus-bad-file-out");
  test::Result stop = test::run_bapbench("tables" + common + test::quote((out / "a").string()));
  INFO(stop.out);
  CHECK(stop.code == 3);
  CHECK(stop.out.find("bapbench: " + (d / "subjects/16/16_05.amc").string() + ":") != std::string::npos);
  CHECK_FALSE(fs::exists(out / "a" / "machine.json"));

  test::Result go = test::run_bapbench("tables" + common + test::quote((out / "b").string()) + " --keep-going");
  INFO(go.out);
  REQUIRE(go.code == 0);
  const std::string line = "bapbench: " + (d / "subjects/16/16_05.amc").string() + ":";
  CHECK(go.out.find(line) != std::string::npos);
  CHECK(go.out.find("(skipped: --keep-going)") != std::string::npos);
  CHECK(go.out.find("skipped 1 files") != std::string::npos);
  const auto mj = test::read_json(out / "b" / "machine.json");
  REQUIRE(mj["skipped"].size() == 1);
  CHECK(mj["skipped"][0]["path"] == "subjects/16/16_05.amc");
  CHECK(mj["data"].size() == 1);
  const auto t2 = report::read_csv(out / "b" / "fps33" / "table2.csv");
  REQUIRE(t2.rows().size() == 1);
  CHECK(t2.at(0, "clip") == "02_03");
  CHECK(read_text_file(out / "b" / "summary.md", 1 << 20).find("16_05.amc") != std::string::npos);
}

TEST_CASE("shards (--shard K/N): every clip in exactly one shard, by its path alone", "[corpus][shard]") {
  const bench::Corpus c = bench::discover_corpus(test::shared_data_dir());
  REQUIRE(c.clips.size() >= 10);
  for (int n = 1; n <= 8; ++n) {
    std::map<std::string, int> owner;
    for (int k = 1; k <= n; ++k)
      for (const auto& s : bench::select_shard(c.clips, k, n)) {
        CHECK(owner.emplace(s.path, k).second);
        CHECK(bench::shard_of(s.path, n) == k);
      }
    CHECK(owner.size() == c.clips.size());
  }
  // 4 shards of the shared corpus all get work (the cluster tests rely on it).
  for (int k = 1; k <= 4; ++k) CHECK_FALSE(bench::select_shard(c.clips, k, 4).empty());
  // Adding a clip moves no other clip.
  std::vector<bench::ClipSpec> more = c.clips;
  more.push_back(more.front());
  more.back().path = "subjects/99/99_01.amc";
  for (int k = 1; k <= 4; ++k) {
    auto a = bench::select_shard(c.clips, k, 4), b = bench::select_shard(more, k, 4);
    std::erase_if(b, [](const auto& s) { return s.path == "subjects/99/99_01.amc"; });
    CHECK(a.size() == b.size());
  }
  CHECK(bench::parse_shard("2/4").k == 2);
  CHECK(bench::parse_shard("2/4").n == 4);
  for (const char* bad : {"0/4", "5/4", "a/b", "3", "2/4x", "-1/4", "1/0", ""})
    CHECK_THROWS_AS(bench::parse_shard(bad), UsageError);
  test::Result r = test::run_bapbench("tables --shard 5/4 --out /nonexistent/x");
  CHECK(r.code == 2);
  CHECK(r.out.find("--shard takes K/N") != std::string::npos);
}

TEST_CASE("select_clips: --clips narrows the corpus the shards are cut from, and indexes it", "[corpus][shard]") {
  const fs::path d = cmu_layout("corpus-select");
  // Motion labels and clip ids both select; the index is the position in the narrowed corpus.
  const bench::ClipSelection all = bench::select_clips(d, {"16_05", "bvh/131_01.bvh", "131_01-bvh"}, {1, 1}, false);
  REQUIRE(all.corpus.clips.size() == 2);
  CHECK(all.corpus.clips[0].clip == "131_01-bvh");
  CHECK(all.corpus.clips[1].clip == "16_05");
  CHECK(all.corpus_index.at("16_05") == 1);
  CHECK(all.clips.size() == 2);
  // Two shards of the narrowed corpus hold each clip once, with the whole corpus's index.
  std::map<std::string, std::size_t> seen;
  for (int k = 1; k <= 2; ++k) {
    const bench::ClipSelection s = bench::select_clips(d, {"16_05", "131_01-bvh"}, {k, 2}, false);
    CHECK(bench::corpus_fingerprint(s.corpus) == bench::corpus_fingerprint(all.corpus));
    for (const auto& c : s.clips) CHECK(seen.emplace(c.clip, s.corpus_index.at(c.clip)).second);
  }
  CHECK(seen == all.corpus_index);
  try {
    (void)bench::select_clips(d, {"nope"}, {1, 1}, false);
    FAIL("no error");
  } catch (const UsageError& e) {
    CHECK(std::string(e.what()) == "--clips nope matches no clip in " + d.string());
  }
}
