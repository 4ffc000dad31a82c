// Writes encoder output for the decoder targets' seed corpora: tests/fuzz/corpus/<codec>/.
// Short clips (a few frames of the real CMU data) under several parameter sets, so the seeds are
// small and still cover every layout the decoders read. Usage: fuzz_make_seeds CORPUS_DIR
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "codecs/codec.h"
#include "base/atomic_file.h"
#include "base/checksum.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/resample.h"

namespace fs = std::filesystem;
using namespace bap;

namespace {

struct Clip {
  std::string name;
  Motion motion;
};

std::vector<Clip> clips() {
  const fs::path data = fs::path(BAPBENCH_SOURCE_DIR) / "data";
  const Skeleton s02 = read_asf(data / "02.asf"), s16 = read_asf(data / "16.asf");
  std::vector<Clip> out;
  out.push_back({"02_03-f9", trim(read_amc(data / "02_03.amc", s02), 0, 9)});
  out.push_back({"16_05-f4", trim(read_amc(data / "16_05.amc", s16), 100, 104)});
  out.push_back({"131_01bvh-f5", trim(read_bvh(data / "131_01.bvh"), 0, 5)});
  out.push_back({"02_01-f1", trim(read_amc(data / "02_01.amc", s02), 0, 1)});  // n = 1: no d at all
  return out;
}

std::string label(const CodecOptions& o) {
  if (o.empty()) return "default";
  std::string s;
  for (const auto& [k, v] : o) s += (s.empty() ? "" : "_") + k + v;
  for (auto& c : s)
    if (c == ':' || c == ',') c = '-';
  return s;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds CORPUS_DIR\n");
    return kExitUsage;
  }
  const fs::path root = argv[1];
  const auto cs = clips();
  std::set<std::uint64_t> seen;
  for (const auto& entry : codec_registry()) {
    for (const auto& opts : entry.seed_options) {  // declared on the codec's entry
      std::unique_ptr<Codec> codec;
      try {
        codec = entry.create(opts);
      } catch (const UsageError& e) {
        std::fprintf(stderr, "skip %s (%s): %s\n", entry.name.c_str(), label(opts).c_str(), e.what());
        continue;
      }
      fs::create_directories(root / entry.name);
      for (const auto& c : cs) {
        // A large table makes a large seed, and libFuzzer's length limit follows the largest: one is enough.
        if (opts.count("bits") && std::stoi(opts.at("bits")) > 10 && c.name != "16_05-f4") continue;
        Encoded enc;
        try {
          enc = codec->encode(c.motion);
        } catch (const UsageError& e) {  // e.g. FDF larger than a BVH clip's m
          std::fprintf(stderr, "skip %s %s (%s): %s\n", entry.name.c_str(), c.name.c_str(), label(opts).c_str(), e.what());
          continue;
        }
        const std::uint64_t h = hash64(std::span<const std::byte>(enc.bytes));
        if (!seen.insert(h).second) continue;  // the same stream under another option set
        const fs::path f = root / entry.name / fmt::format("{}-{}{}", c.name, label(opts), entry.extension);
        write_file_atomic(f, enc.bytes);
        std::printf("%s %zu bytes\n", f.c_str(), enc.bytes.size());
      }
    }
  }
  return kExitOk;
} catch (const std::exception& e) {
  std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
  return kExitFailure;
}
