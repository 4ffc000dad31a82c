// Resource bounds: a decoder never allocates what a header merely claims, a decoder's memory is a
// bounded multiple of its input plus the declared output, and every parser stops at its line-length
// and file-size limits with an error naming the file, the place and the limit.
#include <catch2/catch.hpp>

#include <cstring>
#include <functional>
#include <string>

#include "codecs/codec.h"
#include "base/atomic_file.h"
#include "base/checksum.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/motion/resample.h"
#include "memory_limit.h"
#include "test_data.h"

using namespace bap;
using bap::test::Ended;
using bap::test::ended_name;
using bap::test::run_with_memory_cap;

namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;

const Skeleton& skel02() {
  static const Skeleton s = read_asf(test::data_file("02.asf"));
  return s;
}

const Motion& clip02_03() {
  static const Motion m = read_amc(test::data_file("02_03.amc"), skel02());
  return m;
}

void put_u32(std::vector<std::byte>& b, std::size_t off, std::uint32_t v) { std::memcpy(b.data() + off, &v, 4); }

// Recomputes the XXH32 trailer, so a test reaches the header checks rather than the checksum.
void reseal(std::vector<std::byte>& b) {
  const std::uint32_t sum = container_checksum(std::span(b).first(b.size() - 4));
  std::memcpy(b.data() + b.size() - 4, &sum, 4);
}

std::vector<std::byte> encode_with(const std::string& codec, const Motion& m, const CodecOptions& o = {}) {
  return find_codec(codec).create(o)->encode(m).bytes;
}

// Probe, then decode_motion (which sizes its output from the probe): both under the cap.
Ended probe_and_decode(const std::vector<std::byte>& bytes, std::size_t cap) {
  return run_with_memory_cap(cap, [&] {
    const auto& e = codec_for_stream(bytes, "claim.bin");
    (void)e.create({})->stream_info(bytes, "claim.bin");
    (void)decode_motion(bytes, "claim.bin", skel02());
  });
}

std::string input_error_text(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

}  // namespace

TEST_CASE("every decoder rejects a header claiming n = 2^31 frames before any allocation", "[robustness][bounds]") {
  // Both containers keep n as a u32 at byte 8 (codecs/bapindex/FORMAT.md, codecs/mpeg4/FORMAT.md).
  for (const auto& entry : codec_registry()) {
    std::vector<std::byte> bytes;
    try {
      bytes = encode_with(entry.name, trim(clip02_03(), 0, 20));
    } catch (const UsageError& e) {
      WARN(entry.name << " not available: " << e.what());
      continue;
    }
    INFO(entry.name);
    put_u32(bytes, 8, 1u << 31);
    reseal(bytes);
    const std::string file = "claim" + entry.extension;
    const std::string msg = input_error_text([&] { (void)entry.create({})->stream_info(bytes, file); });
    INFO(msg);
    CHECK(msg.rfind(file + ":byte 8: ", 0) == 0);
    CHECK(msg.find("2147483648") != std::string::npos);
    // 2^31 × 62 floats would be 532 GB; the cap allows 1 MiB.
    const Ended e = probe_and_decode(bytes, kMiB);
    INFO(ended_name(e));
    CHECK(e == Ended::input_error);
  }
}

TEST_CASE("bapindex: every header claim within the sanity limits is checked against the file length",
          "[robustness][bounds]") {
  const auto good = encode_with("bapindex", trim(clip02_03(), 0, 20), {{"nd", "4"}});
  struct Claim {
    std::size_t offset;
    std::uint32_t value;
    const char* what;
  };
  // The largest n and nd the format allows, m at its limit: each would size a huge output or loop.
  for (const Claim c : {Claim{8, 1u << 24, "n = 2^24"}, Claim{12, 4096, "m = 4096"}, Claim{20, (1u << 24) - 1, "nd"},
                        Claim{8, 1, "n = 1"}}) {
    auto bytes = good;
    put_u32(bytes, c.offset, c.value);
    reseal(bytes);
    INFO(c.what);
    const Ended e = probe_and_decode(bytes, kMiB);
    INFO(ended_name(e));
    CHECK(e == Ended::input_error);
  }
}

TEST_CASE("every decoder's memory is bounded by its input and its declared output", "[robustness][bounds]") {
  const Motion m = trim(clip02_03(), 0, 120);
  const std::size_t output = 4 * static_cast<std::size_t>(m.X.size());
  for (const auto& entry : codec_registry()) {
    std::vector<std::byte> bytes;
    try {
      bytes = encode_with(entry.name, m);
    } catch (const UsageError& e) {
      WARN(entry.name << " not available: " << e.what());
      continue;
    }
    INFO(entry.name << ": " << bytes.size() << " bytes in, " << output << " bytes out");
    // The output, plus 64× the input for tables and models, plus 4 MiB for the skeleton and the rest.
    const std::size_t cap = output + 64 * bytes.size() + 4 * kMiB;
    const Ended ok = run_with_memory_cap(cap, [&] {
      Motion back = decode_motion(bytes, "bounded.bin", skel02());
      if (back.X.rows() != m.X.rows()) throw std::logic_error("wrong frame count");
    });
    INFO(ended_name(ok));
    CHECK(ok == Ended::returned);
  }
}

TEST_CASE("BVH: 'Frames: 2147483648' over a short body is refused without reserving for the claim",
          "[robustness][bounds]") {
  const std::string text = read_text_file(test::data_file("131_01.bvh"), kDefaultMaxFileBytes);
  const auto motion = text.find("MOTION");
  REQUIRE(motion != std::string::npos);
  const auto frames_line = text.find("Frames:", motion);
  const auto eol = text.find('\n', frames_line);
  std::string claimed = text.substr(0, frames_line) + "Frames: 2147483648" + text.substr(eol);
  claimed = claimed.substr(0, claimed.find('\n', claimed.find("Frame Time:") + 200) + 1);  // a few frames
  // The full claim would be 2^31 × 62 floats; the text itself is ~10 KB.
  const Ended e = run_with_memory_cap(8 * kMiB, [&] { (void)parse_bvh(claimed, "claim.bvh"); });
  INFO(ended_name(e));
  CHECK(e == Ended::input_error);
  const std::string msg = input_error_text([&] { (void)parse_bvh(claimed, "claim.bvh"); });
  INFO(msg);
  CHECK(msg.find("2147483648") != std::string::npos);
}

TEST_CASE("parsers stop at the line-length limit and name the line", "[robustness][limits]") {
  const std::string asf = read_text_file(test::data_file("02.asf"), kDefaultMaxFileBytes);
  const std::string amc = read_text_file(test::data_file("02_03.amc"), kDefaultMaxFileBytes);
  const std::string bvh = read_text_file(test::data_file("131_01.bvh"), kDefaultMaxFileBytes);
  // The real files pass the default limit (64 KiB per line).
  CHECK_NOTHROW(parse_asf(asf, "02.asf"));
  CHECK_NOTHROW(parse_amc(amc, "02_03.amc", skel02()));
  CHECK_NOTHROW(parse_bvh(bvh, "131_01.bvh"));

  SECTION("a configured limit below the longest real line") {
    ReadOptions o;
    o.max_line_bytes = 40;  // 02.asf line 1 is short; its first limits line is longer
    const std::string msg = input_error_text([&] { (void)parse_asf(asf, "02.asf", o); });
    INFO(msg);
    CHECK(msg.rfind("02.asf:", 0) == 0);
    CHECK(msg.find("above the limit of 40") != std::string::npos);
    o.max_line_bytes = 600;  // BVH frame lines are ~700 bytes: the first one (after the header) fails
    const std::string bmsg = input_error_text([&] { (void)parse_bvh(bvh, "131_01.bvh", o); });
    INFO(bmsg);
    CHECK(bmsg.find("above the limit of 600") != std::string::npos);
    CHECK(bmsg.rfind("131_01.bvh:", 0) == 0);
  }
  SECTION("a default-limit overrun in a real file, at the line it happens") {
    // An AMC with a 100,000-byte comment inserted after line 3.
    const std::size_t line3 = [&] {
      std::size_t p = 0;
      for (int i = 0; i < 3; ++i) p = amc.find('\n', p) + 1;
      return p;
    }();
    const std::string long_line = amc.substr(0, line3) + "#" + std::string(100000, 'x') + "\n" + amc.substr(line3);
    const std::string msg = input_error_text([&] { (void)parse_amc(long_line, "long.amc", skel02()); });
    INFO(msg);
    CHECK(msg.rfind("long.amc:4: ", 0) == 0);
    CHECK(msg.find("100001 bytes long, above the limit of 65536") != std::string::npos);
  }
}

TEST_CASE("parsers and file readers stop at the file-size limit", "[robustness][limits]") {
  ReadOptions o;
  o.max_file_bytes = 100000;  // 02_03.amc is 138,258 bytes
  const auto path = test::data_file("02_03.amc");
  const std::string msg = input_error_text([&] { (void)read_amc(path, skel02(), o); });
  INFO(msg);
  CHECK(msg.find(path.string()) == 0);
  CHECK(msg.find("100000") != std::string::npos);

  const std::string amc = read_text_file(path, kDefaultMaxFileBytes);
  const std::string pmsg = input_error_text([&] { (void)parse_amc(amc, "02_03.amc", skel02(), o); });
  CHECK(pmsg.rfind("02_03.amc: ", 0) == 0);
  CHECK(pmsg.find("above the limit of 100000") != std::string::npos);
  o.max_file_bytes = 5000;  // 02.asf is 7,268 bytes
  CHECK(input_error_text([&] { (void)read_asf(test::data_file("02.asf"), o); }).find("5000") != std::string::npos);
  o.max_file_bytes = 500000;  // 131_01.bvh is 716,137 bytes
  CHECK(input_error_text([&] { (void)read_bvh(test::data_file("131_01.bvh"), o); }).find("500000") !=
        std::string::npos);
  // The binary reader the decode command uses has the same ceiling.
  const std::string bmsg = input_error_text([&] { (void)read_binary_file(path, 1000); });
  INFO(bmsg);
  CHECK(bmsg.find("1000") != std::string::npos);
}

TEST_CASE("the memory cap itself: it stops an allocation above it and lets one below through",
          "[robustness][bounds]") {
  // 64 MiB of floats against a 1 MiB cap, the way a decoder trusting a header would size its output.
  const Ended big = run_with_memory_cap(kMiB, [] {
    MotionMatrix X(1 << 18, 64);
    X.setZero();
  });
  INFO(ended_name(big));
  CHECK((big == Ended::bad_alloc || big == Ended::over_limit));
  const Ended small = run_with_memory_cap(kMiB, [] {
    MotionMatrix X(100, 62);
    X.setZero();
  });
  INFO(ended_name(small));
  CHECK(small == Ended::returned);
}
