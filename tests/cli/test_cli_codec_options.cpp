// Every codec option, declared once on its entry, is a flag of `encode` (and, for decode options, of
// `decode`); a bad value exits 2 naming what is allowed.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "test_data.h"
#include "tests/cli/cli_run.h"

namespace {

using bap::test::CliResult;

CliResult run(const std::string& args) { return bap::test::run_bapbench(args, bap::test::Stderr::merged); }

std::string clip() { return bap::test::data_file("02_03.amc").string(); }

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("peer options set from encode change the stream the peer writes", "[cli][options]") {
  const auto dir = bap::test::scratch_dir("cli-codec-options");
  struct Case {
    const char* codec;
    const char* option;  // a non-default value
  };
  for (const Case c : {Case{"quant-zstd", "--level 3"}, Case{"quant-xz", "--preset 6"}, Case{"quant-brotli", "--quality 5"},
                       Case{"quant-rans", "--order 0"}, Case{"zfp", "--tolerance 4"}}) {
    INFO(c.codec << " " << c.option);
    const auto given = dir / (std::string(c.codec) + "-given");
    const auto plain = dir / (std::string(c.codec) + "-default");
    const CliResult r = run(std::string("encode --codec ") + c.codec + " " + c.option + " " + clip() + " -o " + given.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    REQUIRE(run(std::string("encode --codec ") + c.codec + " " + clip() + " -o " + plain.string()).code == 0);
    // The option reached the library: the streams differ (zstd 3 vs 22, xz 6 vs 9e, brotli 5 vs 11,
    // rANS order 0 vs 1, zfp tolerance 4 vs 8).
    CHECK(bytes_of(given) != bytes_of(plain));
  }
}

TEST_CASE("a bad codec option value exits 2 with the allowed range or choices", "[cli][options]") {
  const auto out = (bap::test::scratch_dir("cli-codec-options-bad") / "x").string();
  struct Case {
    const char* args;
    const char* says;
  };
  for (const Case c : {Case{"--codec quant-zstd --level 23", "an integer in 1..22"},
                       Case{"--codec quant-xz --preset 10", "one of: 0, 0e, 1"},
                       Case{"--codec quant-brotli --quality 12", "an integer in 0..11"},
                       Case{"--codec quant-rans --order 2", "an integer in 0..1"},
                       Case{"--codec zfp --tolerance 0", "a number in 0.001..1000000"},
                       Case{"--codec bapindex --bits 17", "an integer in 1..16"},
                       Case{"--codec bapindex --lut median", "one of: selective, mean, weighted"},
                       Case{"--codec bounded-rans --max-error 0", "a number in 0.0001..1000"},
                       Case{"--codec quant-zstd --level three", "is not an integer"}}) {
    const CliResult r = run(std::string("encode ") + c.args + " " + clip() + " -o " + out);
    INFO(c.args << "\n" << r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find(c.says) != std::string::npos);
  }
}

TEST_CASE("an option the chosen codec does not declare is refused, naming its options", "[cli][options]") {
  const auto out = (bap::test::scratch_dir("cli-codec-options-foreign") / "x").string();
  const CliResult r = run("encode --codec quant-zstd --fdf 6 " + clip() + " -o " + out);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("quant-zstd has no such option") != std::string::npos);
  CHECK(r.out.find("--step, --level") != std::string::npos);
}

TEST_CASE("bounded-rans' FK-verified step search is --verify-bound, not bapindex's checksum --verify",
          "[cli][options]") {
  const auto dir = bap::test::scratch_dir("cli-codec-options-verify");
  const CliResult fast = run("encode --codec bounded-rans --verify-bound=0 " + clip() + " -o " + (dir / "a.bra").string());
  INFO(fast.out);
  CHECK(fast.code == 0);
  CHECK(fast.out.find("verify-bound=0") != std::string::npos);
  const CliResult wrong = run("encode --codec bounded-rans --verify=0 " + clip() + " -o " + (dir / "b.bra").string());
  CHECK(wrong.code == 2);
  CHECK(wrong.out.find("bounded-rans has no such option") != std::string::npos);
}

TEST_CASE("`codecs --json` lists each option's kind, range or choices, and the entry's capabilities",
          "[cli][options]") {
  const CliResult r = run("codecs --json");
  REQUIRE(r.code == 0);
  CHECK(r.out.find("\"allowed\": \"an integer in 1..16\"") != std::string::npos);  // bapindex --bits
  CHECK(r.out.find("\"traffic_counter\": true") != std::string::npos);
  CHECK(r.out.find("\"decoder_paths\"") != std::string::npos);
  CHECK(r.out.find("\"frontier_sweep\"") != std::string::npos);
}
