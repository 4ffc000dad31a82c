// decode_motion's geometry check for the bounded codecs (issue 30): the 64-bit geometry hash decides,
// the per-bone records name the first bone that differs, on synthetic copies of a real skeleton.
#include <catch2/catch.hpp>

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <string>

#include "base/error.h"
#include "codecs/codec.h"
#include "codecs/motion/io.h"
#include "test_data.h"

using namespace bap;

namespace {
const char* const kBounded[] = {"bounded-rans", "bounded-pack"};

Motion short_clip() {
  const Skeleton s = read_asf(test::data_file("02.asf"));
  Motion m = read_amc(test::data_file("02_03.amc"), s);
  m.X = m.X.topRows(24).eval();
  return m;
}

std::vector<std::byte> encode_with(const char* codec, const Motion& m) {
  return find_codec(codec).create({})->encode(m).bytes;
}

// The InputError decode_motion throws onto `s` (none: "(decoded)").
InputError refusal(const std::vector<std::byte>& bytes, const Skeleton& s) {
  try {
    (void)decode_motion(bytes, "g.bin", s);
  } catch (const InputError& e) {
    return e;
  }
  FAIL("decoded onto a skeleton of another geometry");
  return InputError::whole_file("", "");
}
}  // namespace

TEST_CASE("geometry check: one bone's direction changed names that bone, its record's offset and its length",
          "[registry][geometry]") {
  const Motion m = short_clip();
  Skeleton other = m.skeleton;
  const int i = other.find_bone("lfemur");
  REQUIRE(i > 0);
  other.bones[i].direction.x() += 1e-9;  // same float length, another exact geometry
  REQUIRE(other.geometry_hash() != m.skeleton.geometry_hash());
  REQUIRE(other.bone_geometry()[i].length == m.skeleton.bone_geometry()[i].length);
  for (const char* codec : kBounded) {
    INFO(codec);
    const auto bytes = encode_with(codec, m);
    const StreamInfo info = find_codec(codec).create({})->stream_info(bytes, "g.bin");
    REQUIRE(info.bones.size() == m.skeleton.bones.size());
    CHECK(info.bones == m.skeleton.bone_geometry());
    const InputError e = refusal(bytes, other);
    INFO(e.what());
    CHECK(e.position() == info.bones_at + info.bone_record_bytes * static_cast<std::size_t>(i));
    CHECK(e.reason().find(std::string(codec) + "'s bound was verified on another skeleton geometry: bone lfemur's "
                          "direction, axis or axis order differ (length " +
                          fmt::format("{:.6g}", m.skeleton.bones[i].length) + " in both)") != std::string::npos);
    CHECK(e.reason().find("--retarget decodes it anyway") != std::string::npos);
    // --retarget decodes, and its warning names the bone too.
    DecodeCheck check;
    check.retarget = true;
    const Motion back = decode_motion(bytes, "g.bin", other, {}, {}, &check);
    CHECK(back.frames() == m.frames());
    CHECK(check.warning.find("bone lfemur's direction") != std::string::npos);
    CHECK(check.warning.find("the max-error bound no longer applies") != std::string::npos);
  }
}

TEST_CASE("geometry check: a length changed names the bone and both lengths, visibly different",
          "[registry][geometry]") {
  const Motion m = short_clip();
  Skeleton other = m.skeleton;
  const int i = other.find_bone("rtibia");
  REQUIRE(i > 0);
  // One float step longer: 6 significant digits print the same, so the message prints more.
  const float was = static_cast<float>(other.bones[i].length);
  other.bones[i].length = std::nextafter(was, 1e9f);
  const std::string a = fmt::format("{}", was), b = fmt::format("{}", static_cast<float>(other.bones[i].length));
  REQUIRE(a != b);
  REQUIRE(fmt::format("{:.6g}", was) == fmt::format("{:.6g}", static_cast<float>(other.bones[i].length)));
  for (const char* codec : kBounded) {
    INFO(codec);
    const InputError e = refusal(encode_with(codec, m), other);
    INFO(e.what());
    CHECK(e.reason().find("bone rtibia has length " + a + " in the stream, " + b + " in ") != std::string::npos);
  }
}

TEST_CASE("geometry check: only the root's rest pose changed says so, at the geometry hash", "[registry][geometry]") {
  const Motion m = short_clip();
  Skeleton other = m.skeleton;
  other.root_position.y() += 0.5;
  REQUIRE(other.bone_geometry() == m.skeleton.bone_geometry());
  for (const char* codec : kBounded) {
    INFO(codec);
    const InputError e = refusal(encode_with(codec, m), other);
    INFO(e.what());
    CHECK(e.position() == 40);
    CHECK(e.reason().find("the length unit, root order or rest pose differ") != std::string::npos);
    CHECK(e.reason().find("bone ") == std::string::npos);
  }
  // The same skeleton decodes without a word.
  for (const char* codec : kBounded) {
    DecodeCheck check;
    CHECK(decode_motion(encode_with(codec, m), "g.bin", m.skeleton, {}, {}, &check).frames() == m.frames());
    CHECK(check.warning.empty());
  }
}

TEST_CASE("geometry check: another bone count (an End Site the layout hash leaves out) says so, at the count",
          "[registry][geometry]") {
  const Motion m = short_clip();
  Skeleton other = m.skeleton;
  Bone tip;
  tip.name = "lfemur_end";
  tip.end_site = true;
  tip.parent = other.find_bone("lfemur");
  tip.length = 1;
  other.bones.push_back(tip);
  REQUIRE(other.layout_hash() == m.skeleton.layout_hash());
  for (const char* codec : kBounded) {
    INFO(codec);
    const InputError e = refusal(encode_with(codec, m), other);
    INFO(e.what());
    CHECK(e.position() == 60);
    CHECK(e.reason().find(fmt::format("the stream's skeleton has {} bones (End Sites included), {} has {}",
                                      m.skeleton.bones.size(), other.source, other.bones.size())) != std::string::npos);
  }
}

TEST_CASE("geometry check: bounded-rans refuses a version 2 stream (no bone records) with one line",
          "[registry][geometry]") {
  auto bytes = encode_with("bounded-rans", short_clip());
  const std::uint16_t old = 2;
  std::memcpy(bytes.data() + 4, &old, 2);
  const std::uint32_t sum = container_checksum(std::span(bytes).first(bytes.size() - 4));
  std::memcpy(bytes.data() + bytes.size() - 4, &sum, 4);
  try {
    (void)find_codec("bounded-rans").create({})->stream_info(bytes, "old.bra");
    FAIL("a version 2 stream was read");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("unsupported bounded-rans version 2 (this build reads 3)") != std::string::npos);
    CHECK(std::string(e.what()).find('\n') == std::string::npos);
  }
}
