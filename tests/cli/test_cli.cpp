// The bapbench binary as a user runs it: outputs, files, error messages and exit codes.
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>

#include "base/atomic_file.h"
#include "codecs/motion/io.h"
#include "test_data.h"
#include "tests/cli/cli_run.h"

using namespace bap;

namespace {

using Result = bap::test::CliResult;

Result run(const std::string& args) { return bap::test::run_bapbench(args, bap::test::Stderr::merged); }

std::string data(const std::string& f) { return bap::test::data_file(f).string(); }

}  // namespace

TEST_CASE("info on 02_03 reports 62 DOF and 31 joints, and the level map", "[cli]") {
  Result r = run("info " + data("02_03.amc"));
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find("m         62 dof") != std::string::npos);
  CHECK(r.out.find("joints    31") != std::string::npos);
  CHECK(r.out.find("frames    173") != std::string::npos);
  CHECK(r.out.find("levels    clamp:6") != std::string::npos);
  CHECK(r.out.find("lfemur.rx") != std::string::npos);
  Result d = run("info " + data("02_03.amc") + " --levels depth --fps 33");
  CHECK(d.out.find("frames    48") != std::string::npos);
  CHECK(d.out.find("levels    depth") != std::string::npos);
}

TEST_CASE("positions writes one row per frame with x,y,z per joint", "[cli]") {
  auto dir = bap::test::scratch_dir("cli-positions");
  const auto out = dir / "p.csv";
  Result r = run("positions " + data("16_05.amc") + " --frames 1:10 -o " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  std::string text = read_text_file(out, 1 << 20);
  CHECK(text.rfind("frame,root.x_units,root.y_units,root.z_units,lhipjoint.x_units", 0) == 0);
  CHECK(std::count(text.begin(), text.end(), '\n') == 11);
  CHECK(std::count(text.begin(), text.end(), '\r') == 11);  // RFC 4180 CRLF, the one writer's line ending
  auto first_line_end = text.find('\r');
  std::string header = text.substr(0, first_line_end);
  CHECK(std::count(header.begin(), header.end(), ',') == 3 * 31);
}

TEST_CASE("encode then decode through the CLI: FDF = m is lossless", "[cli][codec]") {
  auto dir = bap::test::scratch_dir("cli-codec");
  Result e = run("encode " + data("02_03.amc") + " --codec bapindex --fdf 62 -o " + (dir / "jog.bai").string());
  INFO(e.out);
  REQUIRE(e.code == 0);
  CHECK(e.out.find("DEF    0.000000") != std::string::npos);
  Result d = run("decode " + (dir / "jog.bai").string() + " --asf " + data("02.asf") + " -o " + (dir / "jog.amc").string());
  INFO(d.out);
  REQUIRE(d.code == 0);
  Motion a = read_motion(data("02_03.amc"));
  Motion b = read_amc(dir / "jog.amc", a.skeleton);
  CHECK(a.X == b.X);
  Result m = run("encode " + data("02_03.amc") + " --codec mpeg4 -o " + (dir / "jog.m4b").string());
  INFO(m.out);
  CHECK(m.code == 0);
  CHECK(m.out.find("ratio") != std::string::npos);
  // The wrong skeleton is refused.
  Result w = run("decode " + (dir / "jog.m4b").string() + " --asf " + data("131.asf") + " -o " + (dir / "x.amc").string());
  CHECK(w.code == 0);  // CMU skeletons share one layout: 131.asf fits 02_03's stream
  write_file_atomic(dir / "tiny.asf",
                    std::string_view(":root\n order TX TY TZ RX RY RZ\n axis XYZ\n:bonedata\n:hierarchy\n begin\n end\n"));
  Result t = run("decode " + (dir / "jog.m4b").string() + " --asf " + (dir / "tiny.asf").string() + " -o " +
                 (dir / "y.amc").string());
  CHECK(t.code == 3);
  CHECK(t.out.find("another skeleton") != std::string::npos);
  CHECK(!std::filesystem::exists(dir / "y.amc"));
}

TEST_CASE("one error style and distinct exit codes", "[cli][errors]") {
  auto dir = bap::test::scratch_dir("cli-errors");
  // bad input: bapbench: <file>:<line>: <reason>, exit 3
  const auto bad = dir / "02_bad.amc";
  std::string amc = read_text_file(data("02_03.amc"), 1 << 20);
  amc.replace(amc.find("lowerback"), 9, "lowerbaxx");
  write_file_atomic(bad, amc);
  std::filesystem::copy_file(data("02.asf"), dir / "02.asf");
  Result r = run("info " + bad.string());
  CHECK(r.code == 3);
  CHECK(r.out.rfind("bapbench: " + bad.string() + ":6: unknown bone 'lowerbaxx'", 0) == 0);
  // a corrupt stream: byte offset
  write_file_atomic(dir / "x.bai", std::string_view("BAI1 and then nonsense"));
  Result c = run("decode " + (dir / "x.bai").string() + " --asf " + data("02.asf") + " -o " + (dir / "x.amc").string());
  CHECK(c.code == 3);
  CHECK(c.out.find(":byte ") != std::string::npos);
  // usage: exit 2
  CHECK(run("encode " + data("02_03.amc") + " --codec nope -o " + (dir / "a").string()).code == 2);
  CHECK(run("encode " + data("02_03.amc") + " --bits 17 -o " + (dir / "a").string()).code == 2);
  CHECK(run("encode " + data("02_03.amc") + " --fdf 63 -o " + (dir / "a").string()).code == 2);
  CHECK(run("nosuchcommand").code == 2);
  // I/O failure: exit 4, and nothing half-written
  Result io = run("positions " + data("02_03.amc") + " -o " + (dir / "missing" / "p.csv").string());
  CHECK(io.code == 4);
  CHECK(io.out.rfind("bapbench: ", 0) == 0);
  // --help documents the exit codes
  Result h = run("--help");
  CHECK(h.code == 0);
  CHECK(h.out.find("3 bad input") != std::string::npos);
}
