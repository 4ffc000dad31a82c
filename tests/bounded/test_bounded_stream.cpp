// The stream: the decoder gives exactly what the encoder verified, at any segment length, and the
// fast decoder equals the scalar reference.
#include <catch2/catch.hpp>

#include "bounded/bounded_test_util.h"
#include "codecs/codec.h"

#include <set>

using namespace bap;
using namespace bap::test;

TEST_CASE("decode(encode(X)) is the encoder's verified reconstruction, bit for bit", "[bounded][stream]") {
  for (const char* name : {"02_03", "05_02", "35_01"}) {
    const Motion& m = bounded_clip(name);
    for (double bound : {0.02, 0.7}) {
      bounded::Params p;
      p.max_error_cm = bound;
      const Encoded e = bounded::encode(m, p);
      const MotionMatrix ref = bounded::reconstruct(m, p);
      const MotionMatrix back = bounded_decode(e.bytes);
      CHECK(same_bits(back, ref));
      MotionMatrix scalar(back.rows(), back.cols());
      bounded::decode_scalar(e.bytes, scalar, "test.bra");
      CHECK(same_bits(back, scalar));
      CHECK(e.size.total() == e.bytes.size());
    }
  }
}

TEST_CASE("segments of any length decode to the same motion, and each costs its models", "[bounded][stream]") {
  const Motion& m = bounded_clip("16_01");
  MotionMatrix first;
  std::size_t previous = 0;
  for (int nd : {512, 64, 7, 2}) {
    bounded::Params p;
    p.nd = nd;
    const Encoded e = bounded::encode(m, p);
    const MotionMatrix back = bounded_decode(e.bytes);
    if (first.size() == 0) first = back;
    INFO("nd " << nd << ": " << e.bytes.size() << " bytes");
    CHECK(same_bits(back, first));
    CHECK(e.bytes.size() > previous);  // shorter segments: more models and first rows
    previous = e.bytes.size();
  }
}

TEST_CASE("each predictor setting round-trips, and automatic is never worse than either", "[bounded][stream]") {
  const Motion& m = bounded_clip("02_01");
  std::map<int, std::size_t> size;
  for (auto pred : {bounded::Predictor::automatic, bounded::Predictor::order1, bounded::Predictor::order2}) {
    bounded::Params p;
    p.predictor = pred;
    const Encoded e = bounded::encode(m, p);
    CHECK(same_bits(bounded_decode(e.bytes), bounded::reconstruct(m, p)));
    size[static_cast<int>(pred)] = e.bytes.size();
  }
  CHECK(size[0] <= size[1]);
  CHECK(size[0] <= size[2]);
}

TEST_CASE("a one-frame and a two-frame motion round-trip", "[bounded][stream][corner]") {
  const Motion& m = bounded_clip("02_03");
  for (Eigen::Index n : {1, 2, 3}) {
    Motion s = m;
    s.X = m.X.topRows(n);
    const Encoded e = bounded::encode(s, {});
    CHECK(same_bits(bounded_decode(e.bytes), bounded::reconstruct(s, {})));
  }
}

TEST_CASE("the registry lists bounded-rans with its options and a frontier grid", "[bounded][registry]") {
  const CodecEntry& e = find_codec("bounded-rans");
  CHECK(e.extension == ".bra");
  REQUIRE(!e.frontier_sweep.empty());
  const auto grid = e.frontier_grid(false);
  REQUIRE(grid.size() >= 4);
  CHECK(e.frontier_grid(true).size() < grid.size());
  for (const auto& o : grid) CHECK_NOTHROW(e.create(o));
  std::set<std::string> names;
  for (const auto& o : e.options) names.insert(o.name);
  CHECK(names == std::set<std::string>{"max-error", "nd", "predictor", "verify-bound", "decoder"});
  CHECK_NOTHROW(e.create({{"max-error", "0.3"}, {"nd", "100"}, {"predictor", "2"}, {"verify-bound", "0"}}));
  CHECK_THROWS_AS(e.create({{"max-error", "0"}}), UsageError);
  CHECK_THROWS_AS(e.create({{"max-error", "abc"}}), UsageError);
  CHECK_THROWS_AS(e.create({{"nd", "1"}}), UsageError);
  CHECK_THROWS_AS(e.create({{"predictor", "3"}}), UsageError);
  CHECK_THROWS_AS(e.create({{"step", "16"}}), UsageError);
  const auto codec = e.create({});
  const Motion& m = bounded_clip("02_03");
  const Encoded enc = codec->encode(m);
  CHECK(&codec_for_stream(enc.bytes, "x.bra") == &e);
  const Motion back = decode_motion(enc.bytes, "x.bra", m.skeleton);
  CHECK(back.frames() == m.frames());
  CHECK(codec->decode_working_bytes(enc.bytes) > 0);
}

TEST_CASE("every decoder path gives the scalar reference's bits — a path the CPU lacks is a usage error",
          "[bounded][stream][simd]") {
  const bounded::DecodePath paths[] = {bounded::DecodePath::scalar, bounded::DecodePath::avx2,
                                       bounded::DecodePath::avx512, bounded::DecodePath::neon};
  int compared = 0;
  for (const char* name : {"02_01", "02_03", "05_02", "16_01", "16_05"}) {
    const Motion& m = bounded_clip(name);
    // Fine bounds escape often (raw varints inside the SIMD loop), coarse ones rarely; short
    // segments leave tails for the scalar loop to finish.
    for (double bound : {0.01, 0.3, 5.0})
      for (int nd : {512, 9}) {
        bounded::Params p;
        p.max_error_cm = bound;
        p.nd = nd;
        const Encoded e = bounded::encode(m, p);
        MotionMatrix ref(m.frames(), m.dofs());
        bounded::decode_scalar(e.bytes, ref, "test.bra");
        for (bounded::DecodePath path : paths) {
          MotionMatrix out(m.frames(), m.dofs());
          if (!bounded::decode_path_supported(path)) {
            CHECK_THROWS_AS(bounded::decode(e.bytes, out, "test.bra", path), UsageError);
            continue;
          }
          bounded::decode(e.bytes, out, "test.bra", path);
          INFO(name << " bound " << bound << " nd " << nd << " path " << bounded::decode_path_name(path));
          CHECK(same_bits(out, ref));
          ++compared;
        }
      }
  }
  CHECK(compared >= 30);  // the scalar path at least, on every case
  // The codec entry takes the path as an option, and refuses one it cannot run.
  const CodecEntry& entry = find_codec("bounded-rans");
  for (bounded::DecodePath path : paths) {
    const std::string v = bounded::decode_path_name(path);
    if (bounded::decode_path_supported(path)) CHECK_NOTHROW(entry.create({{"decoder", v}}));
    else CHECK_THROWS_AS(entry.create({{"decoder", v}}), UsageError);
  }
  CHECK_THROWS_AS(entry.create({{"decoder", "sse9"}}), UsageError);
}
