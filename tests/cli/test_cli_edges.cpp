// Issue #30's table, a row a test: what a new user tried, with the exit code and the one line it now
// gives, and that nothing is left behind after a usage or input error.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include <fmt/format.h>

#include <cstring>
#include <span>
#include <utility>

#include "base/atomic_file.h"
#include "codecs/codec.h"
#include "codecs/motion/io.h"
#include "reports/csv.h"
#include "shell_command.h"
#include "test_data.h"

namespace fs = std::filesystem;

namespace {

std::string q(const std::string& s) { return bap::test::shell_quote(s); }
using Result = bap::test::SplitResult;

// `bapbench args` run in `dir`, stdout and stderr apart.
Result run_in(const fs::path& dir, const std::string& args) {
  std::string cmd = "cd " + q(dir.string()) + " && " + q((fs::path(BAPBENCH_BINARY_DIR) / "bench" / "bapbench").string());
  cmd += " " + args;
  return bap::test::run_split(cmd, (dir.parent_path() / (dir.filename().string() + ".stderr")).string());
}

std::string data(const std::string& f) { return q(bap::test::data_file(f).string()); }

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// One `bapbench: ` line with the code and every expected piece, and the folder as it was.
void expect_error(const fs::path& dir, const std::string& args, int code, std::vector<std::string> says) {
  const auto before = listing(dir);
  const Result r = run_in(dir, args);
  INFO(args << "\nstderr: " << r.err << "stdout: " << r.out);
  CHECK(r.code == code);
  CHECK(r.err.rfind("bapbench: ", 0) == 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  for (const auto& s : says) CHECK(r.err.find(s) != std::string::npos);
  CHECK(listing(dir) == before);
}

// A scratch folder holding `afile`, a regular file.
fs::path scratch(const std::string& name) {
  const fs::path d = bap::test::scratch_dir(name);
  std::ofstream(d / "afile") << "not a folder\n";
  return d;
}

const std::string kQuick = " --no-native --clips jog --min-reps 1 --min-time 0 --meters none --no-frontier "
                           "--max-nd-values 3 --search-reps 1 --progress never";

}  // namespace

TEST_CASE("edges: an unknown or untimed codec in tables --codecs is a usage error before any work", "[cli][edges]") {
  const fs::path d = scratch("edges-codecs");
  expect_error(d, "tables --no-native --clips jog --codecs nosuchcodec --out X", 2,
               {"--codecs: unknown codec 'nosuchcodec'", "known: bapindex", "quant-zstd:level=1,3,19"});
  expect_error(d, "tables --no-native --clips jog --codecs zfp --out X", 2, {"tables decodes no zfp stream", "frontier"});
  expect_error(d, "tables --no-native --clips jog --codecs bai8:bits=4 --out X", 2,
               {"--codecs: bai8 takes no settings", "a stream of the study"});
}

TEST_CASE("edges: tables --codecs with settings checks each value against the codec's specs before any work",
          "[cli][edges]") {
  const fs::path d = scratch("edges-codec-settings");
  expect_error(d, "tables --no-native --clips jog --codecs bounded-pack:max-error=-1 --out X", 2,
               {"--codecs: bounded-pack: --max-error: '-1'", "allowed: a number in"});
  expect_error(d, "tables --no-native --clips jog --codecs quant-zstd:level=99 --out X", 2,
               {"quant-zstd: --level: '99'", "allowed: an integer in 1..22"});
  expect_error(d, "tables --no-native --clips jog --codecs bounded-pack:nosuch=1 --out X", 2,
               {"bounded-pack has no option 'nosuch'", "max-error"});
}

TEST_CASE("edges: duet --codecs takes settings, checked before any worker starts", "[cli][edges][duet]") {
  const fs::path d = scratch("edges-duet-codecs");
  const std::string bin = BAPBENCH_BINARY_DIR "/bench/bapbench";
  expect_error(d, "duet " + bin + " " + bin + " --codecs bounded-pack:max-error=-1 --out D", 2,
               {"--codecs: bounded-pack: --max-error: '-1'", "allowed: a number in"});
  expect_error(d, "duet " + bin + " " + bin + " --codecs zfp --out D", 2, {"the duet decodes no zfp stream"});
  const Result r = run_in(d, "duet " + bin + " " + bin + " --clips jog --no-native --cells decode --rounds 3 "
                             "--max-time 0.01 --progress never --codecs bounded-pack:max-error=0.5 --out D");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto csv = bap::read_text_file(d / "D" / "duet.csv", 1 << 20);
  CHECK(csv.find("bounded-pack@max-error=0.5") != std::string::npos);
  CHECK(csv.find("mpeg4") == std::string::npos);  // only the chosen row is timed
}

TEST_CASE("edges: tables --codecs bounded-pack:max-error=0.1,1 adds a fixed-options Table 2 row per value",
          "[cli][edges]") {
  const fs::path d = scratch("edges-codec-rows");
  const Result r = run_in(d, "tables" + kQuick + " --codecs bounded-pack:max-error=0.1,1 --out T");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto t2 = bap::report::read_csv(d / "T" / "fps33" / "table2.csv");
  for (const std::string bound : {"0.1", "1"}) {
    const std::string p = "bounded_pack@max_error=" + bound;
    INFO(p);
    // The row keeps its bound on the clip (the codec's guarantee), and its decode is the one timed.
    const double max_cm = std::stod(t2.at(0, p + "_max_error_cm"));
    CHECK(max_cm > 0);
    CHECK(max_cm <= std::stod(bound) * 1.0001);
    CHECK(std::stoul(t2.at(0, p + "_bytes")) > 0);
    CHECK_FALSE(t2.at(0, p + "_decode_cost_per_frame").empty());
  }
  // A looser bound takes fewer bytes; the study's own rows are not timed (--codecs).
  CHECK(std::stoul(t2.at(0, "bounded_pack@max_error=1_bytes")) < std::stoul(t2.at(0, "bounded_pack@max_error=0.1_bytes")));
  CHECK(t2.at(0, "mpeg4_decode_cost_per_frame").empty());
  const std::string summary = bap::read_text_file(d / "T" / "summary.md", 1 << 24);
  CHECK(summary.find("bounded-pack@max-error=0.1") != std::string::npos);
}

TEST_CASE("edges: the motion flags work on tables and frontier and land in machine.json", "[cli][edges]") {
  const fs::path d = scratch("edges-motion-flags");
  const std::string flags = " --frames 1:60 --levels depth --source-fps 120 --asf " + data("02.asf");
  const Result t = run_in(d, "tables" + kQuick + flags + " --out T");
  INFO(t.err);
  REQUIRE(t.code == 0);
  auto mj = nlohmann::json::parse(bap::read_text_file(d / "T" / "machine.json", 1 << 24));
  CHECK(mj["options"]["frames"]["value"] == "1:60");
  CHECK(mj["options"]["levels"]["value"] == "depth");
  CHECK(mj["options"]["source-fps"]["value"] == 120.0);
  CHECK(mj["options"]["asf"]["given"] == true);
  // 60 frames at 120 fps, reduced to 33 fps.
  const std::string t1 = bap::read_text_file(d / "T" / "fps33" / "table1.csv", 1 << 20);
  CHECK(t1.find("jog,02_03,17,") != std::string::npos);

  const Result f = run_in(d, "frontier --clips jog --codecs zfp:tolerance=8 --meters none --progress never" + flags + " --out F");
  INFO(f.err);
  REQUIRE(f.code == 0);
  auto fj = nlohmann::json::parse(bap::read_text_file(d / "F" / "machine.json", 1 << 24));
  CHECK(fj["options"]["frames"]["value"] == "1:60");
  CHECK(fj["options"]["levels"]["value"] == "depth");
  CHECK(bap::read_text_file(d / "F" / "frontier.csv", 1 << 20).find("02_03,jog,33,17,zfp") != std::string::npos);

  expect_error(d, "tables --frames 9:3 --out X", 2, {"--frames"});
  expect_error(d, "frontier --levels median --out X", 2, {"--levels"});
  expect_error(d, "tables --asf nosuch.asf --out X", 4, {"nosuch.asf: no such file (--asf)"});
}

TEST_CASE("edges: mpeg4's --bqp is checked by its spec, names the codec in use, and conflicts with --step",
          "[cli][edges]") {
  const fs::path d = scratch("edges-bqp");
  const std::string clip = data("02_03.amc");
  expect_error(d, "encode " + clip + " --codec mpeg4 --bqp 0 -o x.m4b", 2,
               {"mpeg4: --bqp: '0' is out of range; allowed: an integer in 1..31"});
  expect_error(d, "encode " + clip + " --codec mpeg4 --bqp 4 --step 32 -o x.m4b", 2,
               {"mpeg4: --bqp and --step conflict", "give one of them"});
  expect_error(d, "encode " + clip + " --codec mpeg4-fast --bqp x -o x.m4f", 2,
               {"mpeg4-fast: --bqp: 'x' is not an integer; allowed:"});
  expect_error(d, "encode " + clip + " --codec mpeg4 --bqp 4:32 -o x.m4b", 2, {"mpeg4: --bqp: '32' is out of range"});
  const Result ok = run_in(d, "encode " + clip + " --codec mpeg4 --bqp 4:2 -o ok.m4b");
  CHECK(ok.code == 0);
  CHECK(ok.out.find("bqp=4 scale_index=2") != std::string::npos);
}

TEST_CASE("edges: a missing input file or folder exits 4, in every command", "[cli][edges]") {
  const fs::path d = scratch("edges-missing-input");
  expect_error(d, "encode /nonexistent.amc --codec mpeg4 -o x.m4b", 4, {"/nonexistent.amc: no such file"});
  expect_error(d, "compare nodir nodir2", 4, {"nodir: no such folder"});
  expect_error(d, "tables --data nodir --out X", 4, {"nodir"});
  expect_error(d, "decode nosuch.bra --skeleton " + data("02.asf") + " -o y.amc", 4, {"nosuch.bra: no such file"});
  expect_error(d, "info nosuch.bvh", 4, {"nosuch.bvh: no such file"});
  expect_error(d, "merge M nosuchshard", 4, {"nosuchshard: no such folder (SHARD_DIR)"});
}

TEST_CASE("edges: an output under a regular file exits 4 before any work", "[cli][edges]") {
  const fs::path d = scratch("edges-output-under-file");
  const std::string clip = data("02_03.amc");
  expect_error(d, "encode " + clip + " -o afile/x.m4b", 4, {"afile/x.m4b: afile is a file, not a folder (-o)"});
  expect_error(d, "positions " + clip + " -o afile/p.csv", 4, {"afile is a file, not a folder"});
  expect_error(d, "encode " + clip + " -o nofolder/x.m4b", 4, {"the folder nofolder does not exist"});
  // search refuses before its tasks: no progress line, at once.
  expect_error(d, "search " + clip + " --f 0.35 --grid afile/g.csv --progress always", 4,
               {"afile is a file, not a folder (--grid)"});
  expect_error(d, "tables --out afile/t", 4, {"afile is a file, not a folder (--out)"});
  expect_error(d, "frontier --out afile", 4, {"afile: exists and is not a folder (--out)"});
  fs::create_directories(d / "shard");
  expect_error(d, "merge afile/m shard", 4, {"afile is a file, not a folder (OUT)"});
}

TEST_CASE("edges: tables --events with an unknown name leaves no folder", "[cli][edges]") {
  const fs::path d = scratch("edges-events");
  expect_error(d, "tables --events nosuchevent --out T", 2, {"--events: unknown event 'nosuchevent'"});
  CHECK_FALSE(fs::exists(d / "T"));
}

TEST_CASE("edges: '-' is stdin and stdout for encode, decode and positions", "[cli][edges]") {
  const fs::path d = scratch("edges-stdio");
  const std::string clip = data("02_03.amc"), asf = data("02.asf");
  // encode to a file, and to stdout: the same bytes; the summary moves to stderr.
  REQUIRE(run_in(d, "encode " + clip + " --codec bounded-pack -o file.bpk").code == 0);
  const Result e = run_in(d, "encode " + clip + " --codec bounded-pack -o - > piped.bpk");
  CHECK(e.code == 0);
  CHECK(e.err.find("bounded-pack") != std::string::npos);
  CHECK(bap::read_text_file(d / "piped.bpk", 1 << 24) == bap::read_text_file(d / "file.bpk", 1 << 24));
  // decode from stdin to stdout, then positions from stdin to stdout: as the file commands give.
  REQUIRE(run_in(d, "decode file.bpk --skeleton " + asf + " -o file.amc").code == 0);
  const Result dd = run_in(d, "decode - --skeleton " + asf + " -o - < file.bpk > piped.amc");
  CHECK(dd.code == 0);
  CHECK(bap::read_text_file(d / "piped.amc", 1 << 24) == bap::read_text_file(d / "file.amc", 1 << 24));
  REQUIRE(run_in(d, "positions file.amc --asf " + asf + " -o file.csv").code == 0);
  const Result p = run_in(d, "positions - --asf " + asf + " -o - < file.amc");
  CHECK(p.code == 0);
  CHECK(p.out == bap::read_text_file(d / "file.csv", 1 << 24));
  CHECK_FALSE(fs::exists(d / "-"));
  // The error line is unchanged on a pipe.
  expect_error(d, "decode - --skeleton " + asf + " -o - < afile", 3, {"<stdin>:byte 0"});
  expect_error(d, "positions - -o - < file.amc", 2, {"needs its skeleton: pass --asf"});
}

TEST_CASE("edges: boolean codec options take --opt 0|1, --opt=0|1 and a bare --opt, in encode and decode",
          "[cli][edges]") {
  const fs::path d = scratch("edges-bool");
  const std::string clip = data("02_03.amc"), asf = data("02.asf");
  for (const char* form : {"--verify-bound 0", "--verify-bound=0", "--verify-bound false"}) {
    const Result r = run_in(d, "encode " + clip + " --codec bounded-rans " + form + " -o b.bra");
    INFO(form << ": " << r.err);
    CHECK(r.code == 0);
    CHECK(r.out.find("verify-bound=0") != std::string::npos);
  }
  const Result bare = run_in(d, "encode " + clip + " --codec bapindex --pack -o p.bai");
  CHECK(bare.code == 0);
  CHECK(bare.out.find("packed") != std::string::npos);
  const Result one = run_in(d, "encode " + clip + " --codec bapindex --pack 1 -o p1.bai");
  CHECK(one.code == 0);
  CHECK(bap::read_text_file(d / "p1.bai", 1 << 24) == bap::read_text_file(d / "p.bai", 1 << 24));
  for (const char* form : {"--verify 0", "--verify=0", "--verify"}) {
    const Result r = run_in(d, std::string("decode p.bai --skeleton ") + asf + " " + form + " -o p.amc");
    INFO(form << ": " << r.err);
    CHECK(r.code == 0);
  }
  expect_error(d, "encode " + clip + " --codec bapindex --pack=yes -o q.bai", 2, {"bapindex: --pack: 'yes'", "allowed: 0 or 1"});
  // search's own flags take the same forms.
  for (const char* v : {"0", "1"}) {
    const Result r = run_in(d, "search " + clip + " --frames 1:40 --f 0.5 --nd-step 16 --progress never --json --pack " + v);
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK(nlohmann::json::parse(r.out)["best"]["packed"] == (std::string(v) == "1"));
  }
}

TEST_CASE("edges: decode --help names every codec's streams and its decode options", "[cli][edges]") {
  const fs::path d = scratch("edges-decode-help");
  const Result r = run_in(d, "decode --help");
  CHECK(r.code == 0);
  CHECK(r.out.find("any codec's stream") != std::string::npos);
  CHECK(r.out.find(".bai / .m4b / .m4f") == std::string::npos);
  CHECK(r.out.find("--decoder") != std::string::npos);
  CHECK(r.out.find("--retarget") != std::string::npos);
}

TEST_CASE("edges: progress counters agree and the ETA is never 0 s with work left", "[cli][edges][progress]") {
  const fs::path d = scratch("edges-progress");
  const Result s = run_in(d, "search " + data("02_03.amc") + " --fps 33 --f 0.6 --nd-step 8 --progress always");
  REQUIRE(s.code == 0);
  // "[k/N] ...: QCP search, k of N (b, nd) tasks": one count, said twice.
  const std::regex line(R"(\[(\d+)/(\d+)\] .*QCP search, (\d+) of (\d+) )");
  int seen = 0;
  for (std::sregex_iterator it(s.err.begin(), s.err.end(), line), end; it != end; ++it, ++seen) {
    INFO(it->str());
    CHECK((*it)[1] == (*it)[3]);
    CHECK((*it)[2] == (*it)[4]);
  }
  CHECK(seen > 0);
  const Result t = run_in(d, "tables" + std::string(kQuick).replace(kQuick.find("never"), 5, "always") + " --out T");
  REQUIRE(t.code == 0);
  CHECK(t.err.find("ETA 0 s") == std::string::npos);
  CHECK(s.err.find("ETA 0 s") == std::string::npos);
}

TEST_CASE("edges: frontier --codecs takes settings, checked against the codec's specs", "[cli][edges]") {
  const fs::path d = scratch("edges-codec-settings");
  expect_error(d, "frontier --codecs quant-zstd,3 --out F", 2, {"unknown codec '3'", "quant-zstd:level=1,3,19"});
  expect_error(d, "frontier --codecs quant-zstd:level=1,30 --out F", 2,
               {"quant-zstd: --level: '30' is out of range; allowed: an integer in 1..22"});
  expect_error(d, "frontier --codecs quant-zstd:lvl=1 --out F", 2, {"quant-zstd has no option 'lvl'", "level"});
  expect_error(d, "frontier --codecs bounded-pack:max-error=0.1,x --out F", 2, {"bounded-pack: --max-error: 'x'"});
  const Result r = run_in(d, "frontier --clips jog --frames 1:40 --codecs quant-zstd:level=1,3:step=64,bounded-pack:max-error=0.5,2 "
                             "--meters none --progress never --out F");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string csv = bap::read_text_file(d / "F" / "frontier.csv", 1 << 20);
  CHECK(csv.find("level=1;step=64") != std::string::npos);
  CHECK(csv.find("level=3;step=64") != std::string::npos);
  CHECK(csv.find("level=22") == std::string::npos);
  CHECK(csv.find("max-error=0.5") != std::string::npos);
  CHECK(csv.find("max-error=2") != std::string::npos);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 1 + 4);
}

TEST_CASE("edges: the bounded codecs refuse another subject's skeleton geometry, naming the first bone that differs and both lengths, unless --retarget",
          "[cli][edges][geometry]") {
  const fs::path d = scratch("edges-geometry");
  const std::string clip = data("02_03.amc"), own = data("02.asf"), other = data("05.asf");
  const bap::Skeleton mine = bap::read_asf(bap::test::data_file("02.asf"));
  // Other subjects of 02's layout (bones and dofs), not its lengths: 05 in data/, 01 in ../shared/data/cmu.
  std::vector<fs::path> others = {bap::test::data_file("05.asf")};
  if (!bap::test::shared_cmu_dir().empty()) others.push_back(bap::test::shared_cmu_dir() / "01.asf");
  for (const char* codec : {"bounded-rans", "bounded-pack"}) {
    INFO(codec);
    REQUIRE(run_in(d, std::string("encode ") + clip + " --codec " + codec + " -o s.bin").code == 0);
    for (const fs::path& o : others) {
      INFO(o);
      // The first bone whose record differs, worked out here from the two parsed skeletons; on these
      // subjects it is the first whose length differs.
      const bap::Skeleton theirs = bap::read_asf(o);
      const auto a = mine.bone_geometry(), b = theirs.bone_geometry();
      REQUIRE(a.size() == b.size());
      std::size_t first = 0, first_length = 0;
      while (first < a.size() && a[first] == b[first]) ++first;
      while (first_length < a.size() && a[first_length].length == b[first_length].length) ++first_length;
      REQUIRE(first < a.size());
      REQUIRE(first_length == first);
      // The record's offset: the 62-byte fixed header, then 6 bytes a bone.
      expect_error(d, "decode s.bin --skeleton " + q(o.string()) + " -o x.amc", 3,
                   {fmt::format("s.bin:byte {}: ", 62 + 6 * first),
                    std::string(codec) + "'s bound was verified on another skeleton geometry: ",
                    fmt::format("bone {} has length {:.6g} in the stream, {:.6g} in {}", mine.bones[first].name,
                                a[first].length, b[first].length, o.string()),
                    "--retarget decodes it anyway"});
      const Result r = run_in(d, "decode s.bin --skeleton " + q(o.string()) + " --retarget -o other.amc");
      INFO(r.err);
      CHECK(r.code == 0);
      CHECK(r.err.find("bone " + mine.bones[first].name + " has length") != std::string::npos);
      CHECK(r.err.find("the max-error bound no longer applies") != std::string::npos);
      fs::remove(d / "other.amc");
    }
    const Result same = run_in(d, "decode s.bin --skeleton " + own + " -o own.amc");
    CHECK(same.code == 0);
    CHECK(same.err.empty());
    fs::remove(d / "s.bin");
    fs::remove(d / "own.amc");
  }
  // Angles only: any skeleton of the layout decodes them, as before.
  REQUIRE(run_in(d, "encode " + clip + " --codec mpeg4 -o a.m4b").code == 0);
  const Result a = run_in(d, "decode a.m4b --skeleton " + other + " -o a.amc");
  CHECK(a.code == 0);
  CHECK(a.err.empty());
}

TEST_CASE("edges: a bounded stream whose bone count is huge or a bone off is one line, exit 3", "[cli][edges][geometry]") {
  const fs::path d = scratch("edges-bone-count");
  for (const char* codec : {"bounded-rans", "bounded-pack"}) {
    INFO(codec);
    REQUIRE(run_in(d, std::string("encode ") + data("02_03.amc") + " --codec " + codec + " -o s.bin").code == 0);
    const std::vector<std::byte> good = bap::read_binary_file(d / "s.bin", 1 << 24);
    fs::remove(d / "s.bin");
    // The u16 at 60, resealed so that the size checks, not the checksum, answer. 65535 bones would be
    // 393,210 bytes of records: refused on the file's size before anything is allocated.
    for (const auto& [count, says] : {std::pair<std::uint16_t, std::string>{0xFFFF, "bone count 65535: its 393210 bytes"},
                                      {32, "sizes disagree with the file: 192 bytes of bone records"}}) {
      std::vector<std::byte> bad = good;
      std::memcpy(bad.data() + 60, &count, 2);
      const std::uint32_t sum = bap::container_checksum(std::span(bad).first(bad.size() - 4));
      std::memcpy(bad.data() + bad.size() - 4, &sum, 4);
      bap::write_file_atomic(d / "bad.bin", std::span<const std::byte>(bad));
      expect_error(d, "decode bad.bin --skeleton " + data("02.asf") + " -o x.amc", 3, {"bad.bin:byte ", says});
      fs::remove(d / "bad.bin");
    }
  }
}

TEST_CASE("edges: diff agrees with positions and an independent computation on three clips", "[cli][edges][diff]") {
  const fs::path d = scratch("edges-diff");
  struct Case {
    const char *clip, *asf, *encode;
  };
  for (const Case c : {Case{"02_03.amc", "02.asf", "--codec bapindex"}, Case{"05_02.amc", "05.asf", "--codec mpeg4 --step 256"},
                       Case{"16_01.amc", "16.asf", "--codec quant-zstd --step 1024"}}) {
    INFO(c.clip << " " << c.encode);
    const std::string clip = data(c.clip), asf = data(c.asf);
    REQUIRE(run_in(d, "encode " + clip + " " + c.encode + " -o s.bin").code == 0);
    REQUIRE(run_in(d, "decode s.bin --skeleton " + asf + " -o b.amc").code == 0);
    const Result r = run_in(d, "diff " + clip + " b.amc --skeleton " + asf + " --json");
    INFO(r.err);
    REQUIRE(r.code == 0);
    const auto got = nlohmann::json::parse(r.out);
    REQUIRE(run_in(d, "positions " + clip + " --asf " + asf + " -o a.csv").code == 0);
    REQUIRE(run_in(d, "positions b.amc --asf " + asf + " -o b.csv").code == 0);
    const bap::test::ShellResult py = bap::test::run_command(
        "python3 " + q((fs::path(BAPBENCH_SOURCE_DIR) / "tests" / "cli" / "scripts" / "joint_error.py").string()) + " " +
        q((d / "a.csv").string()) + " " + q((d / "b.csv").string()) + " " + asf);
    REQUIRE(py.code == 0);
    const auto want = nlohmann::json::parse(py.out);
    const double upc = got["metres_per_unit"].get<double>() * 100;  // cm per unit
    // The CSVs hold 6 decimals: agreement to 1e-5 units a joint.
    CHECK(got["def_units"].get<double>() == Approx(want["def_units"].get<double>()).margin(1e-5 * got["joints"].get<double>()));
    CHECK(got["max_error_units"].get<double>() == Approx(want["max_error_units"].get<double>()).margin(1e-5));
    CHECK(got["p99_error_cm"].get<double>() / upc == Approx(want["p99_units"].get<double>()).margin(1e-5));
    CHECK(got["rms_error_cm"].get<double>() / upc == Approx(want["rms_units"].get<double>()).margin(1e-5));
    CHECK(got["max_frame"] == want["max_frame"]);
    CHECK(got["max_joint"] == want["max_joint"]);
    CHECK(got["max_error_units"].get<double>() > 0);
    // encode's own figures are the same metric.
    const Result e = run_in(d, "encode " + clip + " " + c.encode + " -o s2.bin --json");
    CHECK(nlohmann::json::parse(e.out)["def_cm"].get<double>() == Approx(got["def_cm"].get<double>()).epsilon(1e-4));
  }
  const Result same = run_in(d, "diff " + data("02_03.amc") + " " + data("02_03.amc") + " --json");
  REQUIRE(same.code == 0);
  CHECK(nlohmann::json::parse(same.out)["max_error_units"] == 0.0);
  expect_error(d, "diff " + data("02_03.amc") + " " + data("02_01.amc") + " --skeleton " + data("02.asf"), 3, {"frames"});
}

TEST_CASE("edges: tables --json carries Table 1–3 rows beside the file list", "[cli][edges]") {
  const fs::path d = scratch("edges-tables-json");
  const Result r = run_in(d, "tables" + kQuick + " --frames 1:80 --json --out T");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["folders"] == nlohmann::json::array({"fps33"}));
  for (const char* t : {"table1", "table2", "table3"}) {
    INFO(t);
    REQUIRE(j["tables"]["fps33"][t].size() == 1);
    CHECK(j["tables"]["fps33"][t][0]["motion"] == "jog");
  }
  CHECK(j["tables"]["fps33"]["table1"][0]["raw_bytes"].is_number());
  CHECK(j["tables"]["fps33"]["table1"][0]["realtime_128kbps"].is_boolean());
}

TEST_CASE("edges: the figure data is in the order of the swept variable, so no curve doubles back", "[cli][edges][plots]") {
  const fs::path d = scratch("edges-fig-order");
  const Result r = run_in(d, "tables" + kQuick + " --out T");
  REQUIRE(r.code == 0);
  // Fig. 5: each series in increasing f (the point at MPEG-4's size among the others, not last).
  const std::string fig5 = bap::read_text_file(d / "T" / "fps33" / "fig5_jog.csv", 1 << 20);
  std::istringstream in(fig5);
  std::string line;
  std::getline(in, line);
  std::map<std::string, double> last;
  std::map<std::string, int> rows;
  bool mpeg4_point_inside = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto c1 = line.find(','), c2 = line.find(',', c1 + 1);
    const std::string series = line.substr(0, c1);
    const double f = std::stod(line.substr(c1 + 1, c2 - c1 - 1));
    INFO(line);
    if (last.count(series)) CHECK(f >= last[series]);
    last[series] = f;
    ++rows[series];
    if (series == "bai-open" && line.size() > 5 && line.substr(line.size() - 4) == "true" && rows[series] > 1)
      mpeg4_point_inside = true;
  }
  CHECK(rows["bai-open"] > 10);
  CHECK(rows["bai-closed"] > 10);
  CHECK(mpeg4_point_inside);
  // Figs. 4 and 6: the grid by nd, then FDF within each nd.
  for (const char* fig : {"fig4_jog.csv", "fig6_jog.csv"}) {
    INFO(fig);
    std::istringstream g(bap::read_text_file(d / "T" / "fps33" / fig, 1 << 20));
    std::getline(g, line);
    std::pair<long, long> prev{-1, -1};
    int n = 0;
    while (std::getline(g, line)) {
      const auto c1 = line.find(','), c2 = line.find(',', c1 + 1);
      const std::pair<long, long> at{std::stol(line.substr(c1 + 1, c2 - c1 - 1)), std::stol(line.substr(0, c1))};
      CHECK(at > prev);
      prev = at;
      ++n;
    }
    CHECK(n > 3);
  }
}

TEST_CASE("edges: every flag the README and docs show on a command line is one that command takes, and runs",
          "[cli][edges][docs]") {
  const fs::path d = scratch("edges-doc-flags");
  const bap::test::ShellResult r = bap::test::run_command(
      "python3 " + q((fs::path(BAPBENCH_SOURCE_DIR) / "tests" / "cli" / "scripts" / "doc_flags.py").string()) + " " +
      q((fs::path(BAPBENCH_BINARY_DIR) / "bench" / "bapbench").string()) + " " + q(BAPBENCH_SOURCE_DIR) + " " +
      q(d.string()) + " 2>&1");
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK(fs::exists(d / "tables-out" / "fps33" / "table1.csv"));
  CHECK(fs::exists(d / "frontier-out" / "frontier.csv"));
  CHECK(fs::exists(d / "p.csv"));
}
