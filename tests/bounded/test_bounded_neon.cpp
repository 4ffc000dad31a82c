// bounded-rans's NEON symbol decoder against the scalar loop: the same bits on every default clip.
// Built only for aarch64 targets (tests/CMakeLists.txt leaves *neon* test files out of other builds,
// and says so when configuring); in build-arm64 it runs under qemu.
#include <catch2/catch.hpp>

#include "bounded_test_util.h"
#include "codecs/bounded/impl/decoder.h"
#include "test_data.h"

using namespace bap;

TEST_CASE("bounded-rans: an aarch64 build decodes with NEON, and auto picks it", "[bounded][simd][neon]") {
  CHECK(bounded::impl::have_neon());
  CHECK(bounded::decode_path_supported(bounded::DecodePath::neon));
  CHECK(bounded::best_decode_path() == bounded::DecodePath::neon);
  CHECK_FALSE(bounded::decode_path_supported(bounded::DecodePath::avx2));
  CHECK_FALSE(bounded::decode_path_supported(bounded::DecodePath::avx512));
}

TEST_CASE("bounded-rans: NEON decoding is bit-identical to scalar on every default clip", "[bounded][simd][neon]") {
  int compared = 0;
  for (const auto& name : test::default_clips()) {
    const Motion& m = test::bounded_clip(name);
    // Fine bounds escape often (raw varints inside the NEON loop), coarse ones rarely; short
    // segments leave tails for the scalar loop to finish.
    for (double bound : {0.01, 0.3, 5.0})
      for (int nd : {512, 9}) {
        bounded::Params p;
        p.max_error_cm = bound;
        p.nd = nd;
        const Encoded e = bounded::encode(m, p);
        MotionMatrix ref(m.frames(), m.dofs()), out(m.frames(), m.dofs()), automatic(m.frames(), m.dofs());
        bounded::decode_scalar(e.bytes, ref, "test.bra");
        bounded::decode(e.bytes, out, "test.bra", bounded::DecodePath::neon);
        bounded::decode(e.bytes, automatic, "test.bra", bounded::DecodePath::automatic);
        INFO(name << " bound " << bound << " nd " << nd);
        CHECK(test::same_bits(out, ref));
        CHECK(test::same_bits(automatic, ref));
        ++compared;
      }
  }
  CHECK(compared == 42);
}
