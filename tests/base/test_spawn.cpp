// spawn() runs programs with an argv and routes their streams; the callgrind gate depends on both.
#include <catch2/catch.hpp>

#include "base/atomic_file.h"
#include "base/error.h"
#include "base/spawn.h"
#include "test_data.h"

using namespace bap;

TEST_CASE("spawn routes the child's stdout and stderr into files that stay open across exec", "[spawn]") {
  const auto dir = bap::test::scratch_dir("spawn-files");
  SpawnOptions o;
  o.out_file = dir / "out.txt";
  o.err_file = dir / "err.txt";
  // A shell script re-executing itself, as Debian's valgrind wrapper does, needs fd 1 and 2 open.
  const SpawnResult r = spawn({"sh", "-c", "echo to-stdout; echo to-stderr >&2; exec sh -c 'echo again >&2'"}, o);
  CHECK(r.error.empty());
  CHECK(r.exit_code == 0);
  CHECK(read_text_file(dir / "out.txt", 100) == "to-stdout\n");
  CHECK(read_text_file(dir / "err.txt", 100) == "to-stderr\nagain\n");
}

TEST_CASE("spawn passes arguments with spaces and quotes verbatim", "[spawn]") {
  SpawnOptions o;
  o.out = SpawnOptions::Stream::capture;
  const SpawnResult r = spawn({"printf", "[%s]", "it's here", "a \"b\" c", "$HOME"}, o);
  CHECK(r.exit_code == 0);
  CHECK(r.output == "[it's here][a \"b\" c][$HOME]");
}

TEST_CASE("spawn reports exit status, signals and a missing program without throwing", "[spawn]") {
  CHECK(spawn({"sh", "-c", "exit 7"}).exit_code == 7);
  const SpawnResult killed = spawn({"sh", "-c", "kill -TERM $$"});
  CHECK(killed.signaled);
  CHECK(killed.exit_code == 128 + 15);
  const SpawnResult missing = spawn({"bapbench-no-such-program"});
  CHECK_FALSE(missing.ok());
  CHECK(missing.exit_code == -1);
  CHECK(missing.error.find("bapbench-no-such-program") != std::string::npos);
  CHECK(capture_output({"sh", "-c", "printf 'x\\n\\n'"}) == "x");
}
