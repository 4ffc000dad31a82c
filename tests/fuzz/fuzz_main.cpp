// One libFuzzer binary for every target: the environment's BAPBENCH_FUZZ_TARGET names the entry point
// in harness.h (the input formats and every registered codec); BAPBENCH_FUZZ_LIST=1 lists them.
// A clean InputError/UsageError is a rejection; HarnessFailure or any other exception aborts,
// which libFuzzer records as a crash with the input that caused it.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "tests/fuzz/harness.h"

namespace {
const char* target_name() {
  const char* n = std::getenv("BAPBENCH_FUZZ_TARGET");
  return n ? n : "";
}

const bap::fuzz::Target& target() {
  static const bap::fuzz::Target* t = bap::fuzz::find_target(target_name());
  if (!t) {
    std::fprintf(stderr, "fuzz: unknown target '%s' (BAPBENCH_FUZZ_TARGET; BAPBENCH_FUZZ_LIST=1 lists them)\n",
                 target_name());
    std::exit(2);
  }
  return *t;
}
}  // namespace

// Exit status scripts/fuzz reads as "skipped" (with the message below): the code under test is not built yet.
constexpr int kExitUnavailable = 78;  // libFuzzer itself uses 77 (crash), 70 (timeout), 1

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* list = std::getenv("BAPBENCH_FUZZ_LIST"); list && std::string(list) == "1") {
    for (const auto& t : bap::fuzz::targets()) std::printf("%s\n", t.name.c_str());
    std::exit(0);
  }
  const std::string why = target().unavailable();
  if (!why.empty()) {
    std::fprintf(stderr, "fuzz %s: not available: %s\n", target_name(), why.c_str());
    std::exit(kExitUnavailable);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    target().run({data, size});
  } catch (const bap::InputError&) {
  } catch (const bap::UsageError&) {
  } catch (const bap::fuzz::HarnessFailure& e) {
    std::fprintf(stderr, "fuzz %s: invariant broken: %s\n", target_name(), e.what());
    std::abort();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: unexpected exception: %s\n", target_name(), e.what());
    std::abort();
  }
  return 0;
}
