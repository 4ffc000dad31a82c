// The MPEG-4-style codec on every default CMU clip: exact closed-loop round trip, error bounds,
// DEF, coder efficiency, order-0 entropy, I-frame segments, resampling.
#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "codecs/codec.h"
#include "codecs/motion/metrics.h"
#include "codecs/motion/resample.h"
#include "mpeg4/mpeg4_test_util.h"

using namespace bap;
using namespace bap::test;

namespace bap {
CodecEntry mpeg4_codec_entry();
CodecEntry mpeg4_fast_codec_entry();
}  // namespace bap

namespace {

// A first-order upper bound on DEF for per-angle errors ≤ θ (rad) and per-translation errors ≤ τ:
// each joint moves at most √3·τ plus, for every rotated dof above it, θ times its lever arm, and
// no lever arm exceeds the sum of all bone lengths.
double def_bound(const Motion& m, double theta, double tau) {
  double lengths = 0;
  for (const auto& b : m.skeleton.bones) lengths += b.length;
  const double joints = static_cast<double>(m.skeleton.bones.size());
  return joints * (std::sqrt(3.0) * tau + static_cast<double>(m.dofs()) * theta * lengths);
}

}  // namespace

TEST_CASE("mpeg4 on every default clip: decode(encode(X)) is the closed-loop dequantized X", "[mpeg4][data]") {
  for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
    for (const auto& name : default_clips()) {
      const Motion& m = clip(name);
      mpeg4::Params p;
      p.backend = backend;
      mpeg4::CodingStats st;
      const Encoded e = mpeg4::encode(m, p, &st);
      INFO(name << " backend " << static_cast<int>(backend));
      REQUIRE(e.bytes.size() == e.size.total());
      const MotionMatrix ref = mpeg4::closed_loop_reference(m, p);
      const MotionMatrix X = decode_fresh(e.bytes);
      REQUIRE(bitwise_equal(X, ref));

      // Per-value error, in units, at most step/2 against the unit-rounded input; against the float
      // input, step/2 plus the rounding to units (and float rounding of the output).
      const mpeg4::Quantized q = mpeg4::quantize(m, p);
      std::int64_t worst = 0;
      for (std::size_t i = 0; i < q.units.size(); ++i) worst = std::max<std::int64_t>(worst, std::abs(q.units[i] - q.recon[i]));
      REQUIRE(worst <= 16 / 2);
      const double deg_per_unit = 1e-5 * 180 / std::numbers::pi;
      double worst_float_units = 0;
      for (Eigen::Index c = 0; c < m.dofs(); ++c) {
        const bool rot = is_rotation(m.columns[static_cast<std::size_t>(c)].dof);
        const double unit = rot ? deg_per_unit : p.translation_unit;
        for (Eigen::Index t = 0; t < m.frames(); ++t) {
          const double err = std::abs(double(X(t, c)) - double(m.X(t, c))) / unit;
          const double tol = 8.5 + std::abs(double(m.X(t, c))) * 1e-6 / unit;  // float32 output rounding
          REQUIRE(err <= tol);
          worst_float_units = std::max(worst_float_units, err);
        }
      }

      const Distortion d = distortion(m, X);
      const double theta = 8 * 1e-5, tau = 8 * p.translation_unit;
      REQUIRE(d.def <= def_bound(m, theta, tau));
      REQUIRE(d.def > 0);  // step 16 does lose something on real motion

      // The coder is efficient for its model.
      const std::size_t p_frames = static_cast<std::size_t>(m.frames()) - 1;
      REQUIRE(static_cast<double>(e.size.payload) <= std::ceil(st.ideal_adaptive_bits / 8) + 2.0 * static_cast<double>(p_frames));
      REQUIRE(st.symbols == p_frames * static_cast<std::size_t>(m.dofs()));
      const std::size_t raw = 4 * static_cast<std::size_t>(m.frames() * m.dofs());
      REQUIRE(e.bytes.size() < raw);
      fmt::print("{:<10} {:<6} n={:<5} raw={:>7} B  total={:>6} B (header {} tables {} payload {} trailer {})  "
                 "ratio={:5.2f}  ideal={:8.0f} B  order0/col={:8.0f} B  order0/pooled={:8.0f} B ({:.3f} bit/sym)  "
                 "esc={}  DEF={:.4f} ({:.3f} cm)  max={:.3f} cm  max|err|={:.2f} units\n",
                 backend == mpeg4::Backend::fba ? "mpeg4" : "mpeg4-fast", name, m.frames(), raw, e.bytes.size(),
                 e.size.header, e.size.tables, e.size.payload, e.size.trailer, double(raw) / double(e.bytes.size()),
                 st.ideal_adaptive_bits / 8, st.order0_bits / 8, st.order0_bits_pooled / 8,
                 st.order0_bits_pooled / double(st.symbols), st.escapes, d.def, d.def_cm(), d.max_cm(),
                 worst_float_units);
    }
  }
}

TEST_CASE("mpeg4 and mpeg4-fast through their Codec entries", "[mpeg4][data]") {
  const Motion& m = clip("02_03");
  for (const CodecEntry& entry : {mpeg4_codec_entry(), mpeg4_fast_codec_entry()}) {
    auto c = entry.create({{"step", "16"}});
    REQUIRE(c->name() == entry.name);
    const Encoded e = c->encode(m);
    REQUIRE(e.codec == entry.name);
    std::uint32_t magic;
    std::memcpy(&magic, e.bytes.data(), 4);
    REQUIRE(magic == entry.magic);
    const StreamInfo info = c->stream_info(e.bytes, "x" + entry.extension);
    REQUIRE(info.codec == entry.name);
    REQUIRE(info.frames == m.frames());
    REQUIRE(info.dofs == m.dofs());
    REQUIRE(info.fps == m.fps);
    REQUIRE(info.skeleton_hash == m.skeleton.layout_hash());
    Skeleton other = m.skeleton;
    other.bones[1].name += "_renamed";
    REQUIRE(info.skeleton_hash != other.layout_hash());
    MotionMatrix X(info.frames, info.dofs);
    c->decode(e.bytes, X, "x");
    REQUIRE(bitwise_equal(X, mpeg4::closed_loop_reference(m, mpeg4::Params{})));
    // Models and tables the decoder touches: every column's model has at least 2 symbols (3 u16s).
    REQUIRE(c->decode_working_bytes(e.bytes) >= 3 * 2 * static_cast<std::size_t>(m.dofs()));
  }
  // The FBA decoder's tables are smaller than the Fenwick back end's (one array against two).
  const auto fba = mpeg4_codec_entry().create({}), fast = mpeg4_fast_codec_entry().create({});
  REQUIRE(fba->decode_working_bytes(fba->encode(m).bytes) < fast->decode_working_bytes(fast->encode(m).bytes));
}

TEST_CASE("mpeg4 I-frame segments decode exactly and cost size", "[mpeg4][data]") {
  const Motion& m = clip("16_01");
  for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
    mpeg4::Params p;
    p.backend = backend;
    const std::size_t one = mpeg4::encode(m, p).bytes.size();
    for (int k : {1, 2, 30, 120, static_cast<int>(m.frames()), static_cast<int>(m.frames()) + 5}) {
      p.iframe_interval = k;
      const Encoded e = mpeg4::encode(m, p);
      INFO("K=" << k);
      REQUIRE(bitwise_equal(decode_fresh(e.bytes), mpeg4::closed_loop_reference(m, p)));
      if (k < m.frames()) REQUIRE(e.bytes.size() > one);
      // Every I-frame row is the unit-rounded input itself.
      const mpeg4::Quantized q = mpeg4::quantize(m, p);
      for (Eigen::Index t = 0; t < m.frames(); t += k)
        for (Eigen::Index c = 0; c < m.dofs(); ++c) {
          const auto i = static_cast<std::size_t>(t * m.dofs() + c);
          REQUIRE(q.recon[i] == q.units[i]);
        }
    }
  }
}

TEST_CASE("mpeg4 after resampling to 33 fps", "[mpeg4][data]") {
  for (const auto& name : {"02_01", "131_01"}) {
    const Motion r = resample(clip(name), 33);
    REQUIRE(r.fps == 33);
    for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
      mpeg4::Params p;
      p.backend = backend;
      const Encoded e = mpeg4::encode(r, p);
      const MotionMatrix X = decode_fresh(e.bytes);
      REQUIRE(bitwise_equal(X, mpeg4::closed_loop_reference(r, p)));
      REQUIRE(mpeg4::stream_info(e.bytes, "r").fps == 33);
      REQUIRE(distortion(r, X).def <= def_bound(r, 8e-5, 8e-5));
    }
  }
}

TEST_CASE("mpeg4 BQP × bap_pred_scale reproduces steps and per-column quantization", "[mpeg4][data]") {
  const Motion& m = clip("35_01");
  mpeg4::Params plain;  // step 16
  mpeg4::Params scaled;
  scaled.bqp = 8;
  scaled.scale_index = {2};  // 8 × 2 = 16
  REQUIRE(mpeg4::encode(m, plain).bytes == mpeg4::encode(m, scaled).bytes);

  mpeg4::Params per;
  per.bqp = 3;
  for (Eigen::Index c = 0; c < m.dofs(); ++c) per.scale_index.push_back(1 + static_cast<int>(c % 31));
  const auto steps = mpeg4::column_steps(per, static_cast<std::size_t>(m.dofs()));
  for (Eigen::Index c = 0; c < m.dofs(); ++c)
    REQUIRE(steps[static_cast<std::size_t>(c)] == 3 * mpeg4::kBapPredScale[1 + static_cast<std::size_t>(c % 31)]);
  const Encoded e = mpeg4::encode(m, per);
  REQUIRE(bitwise_equal(decode_fresh(e.bytes), mpeg4::closed_loop_reference(m, per)));
  const mpeg4::Quantized q = mpeg4::quantize(m, per);
  for (std::size_t i = 0; i < q.units.size(); ++i)
    REQUIRE(2 * std::abs(q.units[i] - q.recon[i]) <= steps[i % static_cast<std::size_t>(m.dofs())]);
  // Coarser steps give smaller streams on real data.
  mpeg4::Params coarse;
  coarse.step = 256;
  REQUIRE(mpeg4::encode(m, coarse).bytes.size() < mpeg4::encode(m, plain).bytes.size());
}
