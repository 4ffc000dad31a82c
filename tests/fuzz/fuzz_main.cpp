// One libFuzzer binary per target: BAPBENCH_FUZZ_TARGET names the entry point in harness.h.
// A clean InputError/UsageError is a rejection; HarnessFailure or any other exception aborts,
// which libFuzzer records as a crash with the input that caused it.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "tests/fuzz/harness.h"

namespace {
const bap::fuzz::Target& target() {
  static const bap::fuzz::Target* t = bap::fuzz::find_target(BAPBENCH_FUZZ_TARGET);
  if (!t) {
    std::fprintf(stderr, "fuzz: unknown target %s\n", BAPBENCH_FUZZ_TARGET);
    std::abort();
  }
  return *t;
}
}  // namespace

// Exit status scripts/fuzz reads as "skipped" (with the message below): the code under test is not built yet.
constexpr int kExitUnavailable = 78;  // libFuzzer itself uses 77 (crash), 70 (timeout), 1

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string why = target().unavailable();
  if (!why.empty()) {
    std::fprintf(stderr, "fuzz %s: not available: %s\n", BAPBENCH_FUZZ_TARGET, why.c_str());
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
    std::fprintf(stderr, "fuzz %s: invariant broken: %s\n", BAPBENCH_FUZZ_TARGET, e.what());
    std::abort();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: unexpected exception: %s\n", BAPBENCH_FUZZ_TARGET, e.what());
    std::abort();
  }
  return 0;
}
