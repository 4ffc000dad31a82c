// `--decoder scalar|avx2|avx512|neon|auto` on `decode` and `tables`: every loop this CPU runs gives the
// same AMC, the choice is reported, and one that does not apply or is unknown is a usage error.
#include <catch2/catch.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "codecs/bapindex/bapindex.h"
#include "base/atomic_file.h"
#include "test_data.h"
#include "tests/cli/cli_run.h"

using namespace bap;

namespace {

using Result = bap::test::CliResult;

Result run(const std::string& args) { return bap::test::run_bapbench(args, bap::test::Stderr::merged); }

std::string data(const std::string& f) { return bap::test::data_file(f).string(); }

}  // namespace

TEST_CASE("decode --decoder: every loop this CPU runs writes the same AMC and says which ran", "[cli][codec]") {
  auto dir = bap::test::scratch_dir("cli-decoder");
  const std::string bai = (dir / "walk.bai").string();
  Result e = run("encode " + data("02_01.amc") + " --codec bapindex --bits 6 --nd 40 --pack -o " + bai);
  INFO(e.out);
  REQUIRE(e.code == 0);
  const std::string asf = " --asf " + data("02.asf");
  Result s = run("decode " + bai + asf + " --decoder scalar -o " + (dir / "scalar.amc").string());
  INFO(s.out);
  REQUIRE(s.code == 0);
  CHECK(s.out.find("(bapindex, decoder scalar)") != std::string::npos);
  const std::string reference = read_text_file(dir / "scalar.amc", 1 << 24);
  for (const char* path : {"avx2", "avx512", "neon"}) {
    if (!bapindex::decoder_path_supported(bapindex::parse_decoder_path(path))) {
      Result r = run("decode " + bai + asf + " --decoder " + path + " -o " + (dir / "x.amc").string());
      CHECK(r.code == 2);  // asked for a loop this CPU lacks, or this build (another architecture's)
      CHECK((r.out.find("which this CPU lacks") != std::string::npos || r.out.find("is not a choice") != std::string::npos));
      continue;
    }
    const auto out = dir / (std::string(path) + ".amc");
    Result r = run("decode " + bai + asf + " --decoder " + path + " -o " + out.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find(std::string("(bapindex, decoder ") + path + ")") != std::string::npos);
    CHECK(read_text_file(out, 1 << 24) == reference);
  }
  // auto names the widest loop this CPU runs.
  Result a = run("decode " + bai + asf + " -o " + (dir / "auto.amc").string());
  CHECK(a.code == 0);
  const char* widest = bapindex::decoder_path_name(bapindex::resolve_decoder_path(bapindex::DecoderPath::automatic));
  CHECK(a.out.find(std::string("decoder ") + widest + ")") != std::string::npos);
  CHECK(read_text_file(dir / "auto.amc", 1 << 24) == reference);
}

TEST_CASE("decode --decoder: unknown loops and non-bapindex streams are usage errors", "[cli][codec][errors]") {
  auto dir = bap::test::scratch_dir("cli-decoder-errors");
  const std::string bai = (dir / "jog.bai").string(), m4b = (dir / "jog.m4b").string();
  REQUIRE(run("encode " + data("02_03.amc") + " --codec bapindex -o " + bai).code == 0);
  REQUIRE(run("encode " + data("02_03.amc") + " --codec mpeg4 -o " + m4b).code == 0);
  const std::string asf = " --asf " + data("02.asf");
  Result u = run("decode " + bai + asf + " --decoder sse9 -o " + (dir / "u.amc").string());
  CHECK(u.code == 2);
  CHECK(u.out.find("--decoder: 'sse9' is not a choice; allowed: one of: auto, scalar") != std::string::npos);
  CHECK(!std::filesystem::exists(dir / "u.amc"));
  Result m = run("decode " + m4b + asf + " --decoder scalar -o " + (dir / "m.amc").string());
  CHECK(m.code == 2);
  CHECK(m.out.find("--decoder: mpeg4 streams have no such option") != std::string::npos);
  CHECK(!std::filesystem::exists(dir / "m.amc"));
  // bounded-rans streams take the choice too: the scalar loop writes what auto writes.
  const std::string bra = (dir / "jog.bra").string();
  REQUIRE(run("encode " + data("02_03.amc") + " --codec bounded-rans -o " + bra).code == 0);
  Result bs = run("decode " + bra + asf + " --decoder scalar -o " + (dir / "bs.amc").string());
  CHECK(bs.code == 0);
  CHECK(bs.out.find("decoder scalar") != std::string::npos);
  REQUIRE(run("decode " + bra + asf + " -o " + (dir / "ba.amc").string()).code == 0);
  CHECK(bap::read_text_file(dir / "bs.amc", 1 << 24) == bap::read_text_file(dir / "ba.amc", 1 << 24));
  Result bu = run("decode " + bra + asf + " --decoder sse9 -o " + (dir / "bu.amc").string());
  CHECK(bu.code == 2);
  CHECK(!std::filesystem::exists(dir / "bu.amc"));
  Result t = run("tables --decoder sse9 --out " + (dir / "o").string());
  CHECK(t.code == 2);
  CHECK(t.out.find("--decoder: 'sse9' is no codec's decoder path") != std::string::npos);
}

TEST_CASE("tables --decoder scalar: the bapindex decodes run the scalar loop, in machine.json and summary.md",
          "[cli][tables]") {
  auto dir = bap::test::scratch_dir("cli-tables-decoder");
  const auto out = dir / "o";
  Result r = run("tables --decoder scalar --codecs bai8 --clips jog --no-native --no-closed-loop --no-frontier "
                 "--max-nd-values 2 --min-time 0 --min-reps 2 --meters none --progress never --out " +
                 out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  const auto mj = nlohmann::json::parse(read_text_file(out / "machine.json", 1 << 24));
  CHECK(mj["options"]["decoders"]["bapindex"] == "scalar");
  const std::string summary = read_text_file(out / "summary.md", 1 << 24);
  CHECK(summary.find("bapindex: scalar") != std::string::npos);
  CHECK(summary.find("(--decoder scalar)") != std::string::npos);
  // auto resolves to this CPU's widest loop, by name.
  const auto out2 = dir / "o2";
  Result a = run("tables --codecs bai8 --clips jog --no-native --no-closed-loop --no-frontier --max-nd-values 2 "
                 "--min-time 0 --min-reps 2 --meters none --progress never --out " + out2.string());
  REQUIRE(a.code == 0);
  const auto mj2 = nlohmann::json::parse(read_text_file(out2 / "machine.json", 1 << 24));
  CHECK(mj2["options"]["decoders"]["bapindex"] ==
        bapindex::decoder_path_name(bapindex::resolve_decoder_path(bapindex::DecoderPath::automatic)));
}
