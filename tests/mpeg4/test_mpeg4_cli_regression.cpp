// Regression (issue 12, item 1): this mpeg4 encode once ended a segment with padding that broke the
// zero-run stuffing rule, so its own decoder rejected the file (exit 3).
#include <catch2/catch.hpp>
#include <string>

#include "base/atomic_file.h"
#include "shell_command.h"
#include "test_data.h"

namespace {

int run_bapbench(const std::string& args, std::string& out) {
  const bap::test::ShellResult r = bap::test::run_command(std::string(BAPBENCH_BINARY_DIR) + "/bench/bapbench " + args + " 2>&1");
  out += r.out;
  return r.code;
}

}  // namespace

TEST_CASE("mpeg4 encode of 05_02 at 33 fps, I-frames every 15, step 8, decodes", "[mpeg4][cli]") {
  const auto dir = bap::test::scratch_dir("cli-mpeg4-stuffing");
  const std::string amc = bap::test::data_file("05_02.amc").string();
  const std::string asf = bap::test::data_file("05.asf").string();
  const std::string m4b = (dir / "x.m4b").string(), back = (dir / "x.amc").string();
  std::string out;
  const int enc = run_bapbench("encode " + amc + " --codec mpeg4 --fps 33 --iframe 15 --step 8 -o " + m4b, out);
  INFO(out);
  REQUIRE(enc == 0);
  const int dec = run_bapbench("decode " + m4b + " --asf " + asf + " -o " + back, out);
  REQUIRE(dec == 0);
  CHECK(out.find("309 frames × 62 dof") != std::string::npos);
  CHECK(std::filesystem::file_size(back) > 0);
}
