// Codec::sampler for every registered codec: a sampled pose is bit for bit the
// row of a full decode, at the first and last frames and at a fixed
// pseudo-random set between; out-of-range frames refused.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>

#include "codecs/codec.h"
#include "codecs/motion/io.h"
#include "test_data.h"

using namespace bap;
using namespace bap::test;

TEST_CASE("every codec's sampled pose is the row of its full decode (t = 0, n "
          "− 1 and between)",
          "[sampling]") {
  for (const char *name : {"02_01", "05_02"}) {
    Motion m = read_motion(data_file(std::string(name) + ".amc"));
    m.X.conservativeResize(std::min<Eigen::Index>(m.frames(), 300),
                           m.dofs()); // several blocks and segments
    for (const auto &entry : codec_registry()) {
      CodecOptions opt;
      if (entry.name == "bounded-rans")
        opt = {{"nd", "64"}}; // several segments in 300 frames
      if (entry.name == "mpeg4" || entry.name == "mpeg4-fast")
        opt = {{"iframe", "50"}};
      const auto codec = entry.create(opt);
      const Encoded e = codec->encode(m);
      const StreamInfo info = codec->stream_info(e.bytes, "s");
      MotionMatrix full(info.frames, info.dofs);
      codec->decode(e.bytes, full, "s");
      const auto sampler = codec->sampler(e.bytes, "s");
      REQUIRE(sampler->frames() == full.rows());
      REQUIRE(sampler->dofs() == full.cols());
      const Eigen::Index n = full.rows();
      std::vector<Eigen::Index> ts = {0, n - 1, 1, n / 2, 63, 64, 65};
      std::mt19937 rng(3);
      for (int i = 0; i < 12; ++i)
        ts.push_back(
            std::uniform_int_distribution<Eigen::Index>(0, n - 1)(rng));
      std::vector<float> pose(static_cast<std::size_t>(full.cols()));
      for (Eigen::Index t : ts) {
        std::fill(pose.begin(), pose.end(), -12345.f);
        sampler->sample(t, pose);
        INFO(entry.name << " on " << name << ", frame " << t << " of " << n
                        << " (" << codec->sample_cost() << ")");
        CHECK(std::memcmp(pose.data(), full.row(t).data(),
                          pose.size() * sizeof(float)) == 0);
      }
      CHECK_THROWS_AS(sampler->sample(n, pose), UsageError);
      std::vector<float> short_pose(pose.size() - 1);
      CHECK_THROWS_AS(sampler->sample(0, short_pose), UsageError);
    }
  }
}

TEST_CASE("bapindex and mpeg4 samplers: segments, float columns, column order, packed, closed loop, I-frames",
          "[sampling]") {
  // The prefix sampler stops after t's segment and reorders one row; mpeg4's decodes t's segment only.
  Motion m = read_motion(data_file("05_02.amc"));
  m.X.conservativeResize(std::min<Eigen::Index>(m.frames(), 400), m.dofs());
  const std::vector<std::pair<std::string, CodecOptions>> cases = {
      {"bapindex", {{"nd", "37"}, {"fdf", "6"}, {"fdf-order", "level"}}},
      {"bapindex", {{"nd", "50"}, {"bits", "5"}, {"pack", "1"}, {"closed-loop", "1"}}},
      {"bapindex", {{"nd", "1"}, {"bits", "12"}}},
      {"mpeg4", {{"iframe", "1"}}},
      {"mpeg4-fast", {{"iframe", "7"}}},
      {"mpeg4-fast", {}}};
  for (const auto& [name, opt] : cases) {
    const auto codec = find_codec(name).create(opt);
    const Encoded e = codec->encode(m);
    MotionMatrix full(m.frames(), m.dofs());
    codec->decode(e.bytes, full, "s");
    const auto sampler = codec->sampler(e.bytes, "s");
    std::vector<float> pose(static_cast<std::size_t>(m.dofs()));
    // Backwards and forwards, so no state carries from one pose to the next.
    for (Eigen::Index t : {Eigen::Index{399}, Eigen::Index{0}, Eigen::Index{36}, Eigen::Index{37},
                           Eigen::Index{38}, Eigen::Index{200}, Eigen::Index{7}, Eigen::Index{6},
                           Eigen::Index{1}, Eigen::Index{398}}) {
      std::fill(pose.begin(), pose.end(), -12345.f);
      sampler->sample(t, pose);
      INFO(codec->describe() << ", frame " << t);
      CHECK(std::memcmp(pose.data(), full.row(t).data(), pose.size() * sizeof(float)) == 0);
    }
  }
}
