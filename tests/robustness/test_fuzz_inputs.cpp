// Every input the fuzzers found a bug with (tests/fuzz/regressions/<target>/), replayed through the
// fuzzer's own entry point (tests/fuzz/harness.h): it must now end in a clean InputError/UsageError
// that names the file and a reason. Inputs named "ok-*" were wrongly rejected or broke an invariant
// while valid; they must now be accepted. The seed corpora (real clips and encoder output) must be
// accepted with every invariant holding, so the seeds keep exercising the whole decoder.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <algorithm>

#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/resample.h"
#include "test_data.h"
#include "tests/fuzz/harness.h"

namespace fs = std::filesystem;
using namespace bap;

namespace {

std::vector<std::uint8_t> slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename().string().front() != '.') out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

enum class Outcome { accepted, rejected, harness_failure, other };

struct Result {
  Outcome outcome;
  std::string message;
};

Result replay_bytes(const fuzz::Target& t, const std::vector<std::uint8_t>& bytes) {
  try {
    t.run(bytes);
    return {Outcome::accepted, ""};
  } catch (const InputError& e) {
    // A clean rejection names the input (the harness calls it fuzz.*) and gives a reason.
    if (e.file().rfind("fuzz", 0) != 0 || e.reason().empty())
      return {Outcome::other, std::string("InputError without file or reason: ") + e.what()};
    return {Outcome::rejected, e.what()};
  } catch (const UsageError& e) {
    return {Outcome::rejected, e.what()};
  } catch (const fuzz::HarnessFailure& e) {
    return {Outcome::harness_failure, e.what()};
  } catch (const std::exception& e) {
    return {Outcome::other, e.what()};
  }
}

Result replay(const fuzz::Target& t, const fs::path& input) { return replay_bytes(t, slurp(input)); }

const fs::path kFuzzDir = bap::test::source_dir() / "tests" / "fuzz";

}  // namespace

TEST_CASE("every fuzz regression input ends in a clean rejection", "[robustness][fuzz]") {
  std::size_t replayed = 0;
  for (const auto& t : fuzz::targets()) {
    const auto inputs = files_in(kFuzzDir / "regressions" / t.name);
    if (inputs.empty()) continue;
    const std::string why = t.unavailable();
    if (!why.empty()) {
      WARN("target " << t.name << " not available (" << why << "): " << inputs.size() << " inputs not replayed");
      continue;
    }
    for (const auto& in : inputs) {
      const bool must_accept = in.filename().string().rfind("ok-", 0) == 0;
      INFO(t.name << ": " << in.filename().string());
      const Result r = replay(t, in);
      INFO(r.message);
      CHECK(r.outcome == (must_accept ? Outcome::accepted : Outcome::rejected));
      ++replayed;
    }
  }
  // The suite's point is the findings; if it replays nothing, the folder has gone missing.
  REQUIRE(replayed > 0);
}

TEST_CASE("every seed of every available target is accepted with its invariants holding", "[robustness][fuzz]") {
  for (const auto& t : fuzz::targets()) {
    const std::string why = t.unavailable();
    const auto seeds = files_in(kFuzzDir / "corpus" / t.name);
    if (!why.empty()) {
      WARN("target " << t.name << " not available: " << why);
      continue;
    }
    INFO("target " << t.name);
    // A codec's seeds are also encoded from its entry on every run (the test below); the input formats'
    // exist only as files.
    const bool codec = std::any_of(codec_registry().begin(), codec_registry().end(),
                                   [&](const CodecEntry& e) { return e.name == t.name; });
    if (!codec) REQUIRE(!seeds.empty());
    for (const auto& s : seeds) {
      INFO(s.filename().string());
      const Result r = replay(t, s);
      INFO(r.message);
      CHECK(r.outcome == Outcome::accepted);
    }
  }
}

TEST_CASE("every codec's fuzz target accepts the streams of its declared seed options", "[robustness][fuzz]") {
  // Short real clips, as tests/fuzz/make_seeds.cpp takes them: n = 9 and n = 1 (no d at all).
  const Skeleton s02 = read_asf(bap::test::data_file("02.asf"));
  const Motion full = read_amc(bap::test::data_file("02_03.amc"), s02);
  const std::vector<Motion> clips = {trim(full, 0, 9), trim(full, 0, 1)};
  for (const auto& e : codec_registry()) {
    const fuzz::Target* t = fuzz::find_target(e.name);
    INFO("codec " << e.name);
    REQUIRE(t);  // every registered codec has a decoder target
    REQUIRE(!e.seed_options.empty());
    std::size_t accepted = 0;
    for (const auto& opts : e.seed_options)
      for (const auto& clip : clips) {
        Encoded enc;
        try {
          enc = e.create(opts)->encode(clip);
        } catch (const UsageError&) {
          continue;  // an option set a clip cannot take (e.g. more float columns than it has)
        }
        const Result r = replay_bytes(*t, std::vector<std::uint8_t>(reinterpret_cast<const std::uint8_t*>(enc.bytes.data()),
                                                                   reinterpret_cast<const std::uint8_t*>(enc.bytes.data()) +
                                                                       enc.bytes.size()));
        INFO(r.message);
        CHECK(r.outcome == Outcome::accepted);
        ++accepted;
      }
    CHECK(accepted > 0);
  }
}

TEST_CASE("the seed corpora stay small", "[robustness][fuzz]") {
  std::uintmax_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(kFuzzDir / "corpus"))
    if (e.is_regular_file()) total += e.file_size();
  INFO(total << " bytes of seeds");
  CHECK(total > 0);
  CHECK(total < 2u * 1024 * 1024);
}
