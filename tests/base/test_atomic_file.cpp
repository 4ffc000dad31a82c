// Outputs are written to a temp file and renamed: a failed or killed run never clobbers the old file.
#include <catch2/catch.hpp>
#include <csignal>
#include <cstdlib>
#include <sys/wait.h>
#include <unistd.h>

#include "base/atomic_file.h"
#include "base/error.h"
#include "test_data.h"

using namespace bap;

TEST_CASE("AtomicFile writes and replaces", "[atomic]") {
  auto dir = bap::test::scratch_dir("atomic");
  auto f = dir / "out.csv";
  write_file_atomic(f, std::string_view("first\n"));
  CHECK(read_text_file(f, 100) == "first\n");
  write_file_atomic(f, std::string_view("second\n"));
  CHECK(read_text_file(f, 100) == "second\n");
  // no temporaries left behind
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) (void)e, ++files;
  CHECK(files == 1);
}

TEST_CASE("an uncommitted AtomicFile leaves the target untouched", "[atomic]") {
  auto dir = bap::test::scratch_dir("atomic2");
  auto f = dir / "keep.csv";
  write_file_atomic(f, std::string_view("precious\n"));
  {
    AtomicFile a(f);
    a.write(std::string_view("half-written"));
    // destroyed without commit(), as when an exception unwinds
  }
  CHECK(read_text_file(f, 100) == "precious\n");
  CHECK_THROWS_AS(write_file_atomic(dir / "missing" / "x.csv", std::string_view("x")), IoError);
}

TEST_CASE("a process killed before the rename leaves the old file intact", "[atomic][kill]") {
  auto dir = bap::test::scratch_dir("atomic3");
  auto f = dir / "table1.csv";
  write_file_atomic(f, std::string_view("old results\n"));
  pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    setenv(kFailBeforeRenameEnv, "table1.csv", 1);
    write_file_atomic(f, std::string_view("new results that never land\n"));
    _exit(0);  // not reached: the hook raises SIGKILL
  }
  int status = 0;
  waitpid(pid, &status, 0);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGKILL);
  CHECK(read_text_file(f, 100) == "old results\n");
}

TEST_CASE("read limits are enforced before reading", "[atomic]") {
  auto dir = bap::test::scratch_dir("atomic4");
  write_file_atomic(dir / "big", std::string(1000, 'x'));
  CHECK_THROWS_AS(read_text_file(dir / "big", 999), InputError);
  CHECK_THROWS_AS(read_text_file(dir / "absent", 999), IoError);
}
