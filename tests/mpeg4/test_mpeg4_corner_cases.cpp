// Synthetic corner cases real clips lack: Euler wraps and root jumps (escapes), constant motion,
// one- and two-frame motions, extreme steps.
#include <catch2/catch.hpp>

#include <random>

#include "codecs/motion/metrics.h"
#include "mpeg4/mpeg4_test_util.h"

using namespace bap;
using namespace bap::test;

TEST_CASE("mpeg4 escapes Euler wraps and root jumps without losing a value", "[mpeg4][synthetic]") {
  Motion m = synthetic_like(clip("02_01"), 200);
  // A ±360° wrap in a rotation column and a root jump of 50 length units, every 17 frames.
  for (Eigen::Index t = 0; t < m.frames(); ++t) {
    if ((t / 17) % 2) {
      m.X(t, 4) += 360.0f;
      m.X(t, 0) += 50.0f;
    }
  }
  for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
    mpeg4::Params p;
    p.backend = backend;
    mpeg4::CodingStats st;
    const Encoded e = mpeg4::encode(m, p, &st);
    REQUIRE(st.escapes >= 2 * (200 / 17));
    REQUIRE(st.max_alphabet <= 4096);
    REQUIRE(bitwise_equal(decode_fresh(e.bytes), mpeg4::closed_loop_reference(m, p)));
    const auto q = mpeg4::quantize(m, p);
    for (std::size_t i = 0; i < q.units.size(); ++i) REQUIRE(std::abs(q.units[i] - q.recon[i]) <= 8);
  }
}

TEST_CASE("mpeg4 on constant, one-frame and two-frame motions", "[mpeg4][synthetic]") {
  const Motion& base = clip("35_01");
  for (Eigen::Index n : {1, 2, 3}) {
    Motion m = synthetic_like(base, n);
    for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
      for (int k : {0, 1, 2}) {
        mpeg4::Params p;
        p.backend = backend;
        p.iframe_interval = k;
        const Encoded e = mpeg4::encode(m, p);
        INFO("n=" << n << " K=" << k);
        REQUIRE(bitwise_equal(decode_fresh(e.bytes), mpeg4::closed_loop_reference(m, p)));
        if (n == 1) REQUIRE(e.size.payload == 0);
      }
    }
  }
  Motion still = synthetic_like(base, 500);
  for (Eigen::Index t = 1; t < still.frames(); ++t) still.X.row(t) = still.X.row(0);
  mpeg4::CodingStats st;
  const Encoded e = mpeg4::encode(still, {}, &st);
  REQUIRE(st.order0_bits == 0.0);
  REQUIRE(st.escapes == 0);
  REQUIRE(bitwise_equal(decode_fresh(e.bytes), still.X.cast<float>().eval()) == false);  // units rounding
  REQUIRE(bitwise_equal(decode_fresh(e.bytes), mpeg4::closed_loop_reference(still, {})));
  // 499 frames of 62 certain symbols: little more than the flushes.
  REQUIRE(e.size.payload <= 499 * 2 + 64);
}

TEST_CASE("mpeg4 with noisy input, fine and coarse steps, and large alphabets", "[mpeg4][synthetic]") {
  Motion m = synthetic_like(clip("16_05"), 300);
  std::mt19937 rng(12);
  std::normal_distribution<float> noise(0, 2.0f);
  for (Eigen::Index t = 0; t < m.frames(); ++t)
    for (Eigen::Index c = 0; c < m.dofs(); ++c) m.X(t, c) += noise(rng);
  for (int step : {1, 3, 16, 1000, 65535}) {
    for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
      mpeg4::Params p;
      p.step = step;
      p.backend = backend;
      mpeg4::CodingStats st;
      const Encoded e = mpeg4::encode(m, p, &st);
      INFO("step " << step);
      REQUIRE(st.max_alphabet <= 4096);
      REQUIRE(bitwise_equal(decode_fresh(e.bytes), mpeg4::closed_loop_reference(m, p)));
      if (backend == mpeg4::Backend::fba)
        REQUIRE(static_cast<double>(e.size.payload) <= std::ceil(st.ideal_adaptive_bits / 8) + 2.0 * 299);
      const auto q = mpeg4::quantize(m, p);
      for (std::size_t i = 0; i < q.units.size(); ++i) REQUIRE(2 * std::abs(q.units[i] - q.recon[i]) <= step);
    }
  }
}
