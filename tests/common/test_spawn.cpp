// spawn(): an argv with no shell in between, the child's streams routed to files or a pipe.
#include <catch2/catch.hpp>

#include <filesystem>

#include "codecs/common/atomic_file.h"
#include "codecs/common/spawn.h"
#include "test_data.h"

using namespace bap;
namespace fs = std::filesystem;

TEST_CASE("spawn routes the child's stdout and stderr into files that outlive its exec", "[spawn]") {
  const fs::path dir = test::scratch_dir("spawn-files");
  SpawnOptions o;
  o.out_file = dir / "out.txt";
  o.err_file = dir / "err's log.txt";
  const SpawnResult r = spawn({"sh", "-c", "echo to-out; echo to-err >&2; exit 3"}, o);
  CHECK(r.error.empty());
  CHECK(r.exit_code == 3);
  CHECK_FALSE(r.ok());
  CHECK(read_text_file(dir / "out.txt", 1000) == "to-out\n");
  CHECK(read_text_file(dir / "err's log.txt", 1000) == "to-err\n");
}

TEST_CASE("spawn passes arguments as typed and says why a program could not start", "[spawn]") {
  SpawnOptions o;
  o.out = SpawnOptions::Stream::capture;
  const SpawnResult r = spawn({"printf", "%s|", "it's here", "a \"b\" c"}, o);
  REQUIRE(r.ok());
  CHECK(r.output == "it's here|a \"b\" c|");
  const SpawnResult missing = spawn({"/nonexistent/program-xyz"});
  CHECK_FALSE(missing.ok());
  CHECK_FALSE(missing.error.empty());
}
