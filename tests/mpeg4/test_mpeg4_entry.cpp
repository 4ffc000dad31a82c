// The mpeg4 / mpeg4-fast registry entries: documented options, the frontier grid, and an encode
// that computes no statistics giving the same bytes as one that does.
#include <catch2/catch.hpp>

#include "codecs/codec.h"
#include "mpeg4/mpeg4_test_util.h"

namespace bap {
CodecEntry mpeg4_codec_entry();
CodecEntry mpeg4_fast_codec_entry();
}  // namespace bap

using namespace bap;

TEST_CASE("mpeg4 entries document every option create() takes, and sweep step 1..4096", "[mpeg4][entry]") {
  for (const CodecEntry& e : {mpeg4_codec_entry(), mpeg4_fast_codec_entry()}) {
    INFO(e.name);
    std::vector<std::string> names;
    for (const OptionSpec& o : e.options) {
      names.push_back(o.name);
      CHECK(!o.type_label().empty());
      CHECK(!o.help.empty());
      // Each documented default is accepted as given.
      if (!o.default_value.empty()) CHECK_NOTHROW(e.create({{o.name, o.default_value}}));
    }
    CHECK(names == std::vector<std::string>{"step", "iframe", "bqp", "translation-unit"});
    CHECK_THROWS_AS(e.create({{"stepp", "16"}}), UsageError);
    REQUIRE(!e.frontier_sweep.empty());
    const auto full = e.frontier_grid(false), reduced = e.frontier_grid(true);
    REQUIRE(full.size() == 13);
    for (std::size_t k = 0; k < full.size(); ++k) {
      CHECK(full[k].size() == 1);
      CHECK(full[k].at("step") == std::to_string(1 << k));
    }
    std::vector<std::string> r;
    for (const auto& o : reduced) r.push_back(o.at("step"));
    CHECK(r == std::vector<std::string>{"4", "16", "64", "256", "1024"});
    // Every point creates a codec whose description carries its step.
    for (const auto& o : full) CHECK(e.create(o)->describe().find("step=" + o.at("step") + " ") != std::string::npos);
  }
}

TEST_CASE("mpeg4 encode without statistics gives the same stream as with them", "[mpeg4][entry]") {
  const Motion& m = test::clip("16_01");
  for (const auto backend : {mpeg4::Backend::fba, mpeg4::Backend::range}) {
    mpeg4::Params p;
    p.backend = backend;
    p.iframe_interval = 40;
    mpeg4::CodingStats st;
    const Encoded with = mpeg4::encode(m, p, &st);
    const Encoded without = mpeg4::encode(m, p);
    CHECK(with.bytes == without.bytes);
    CHECK(st.ideal_adaptive_bits > 0);
    CHECK(st.order0_bits > 0);
    // The ideal adaptive length is a lower bound of the payload.
    CHECK(static_cast<double>(with.size.payload) * 8 >= st.ideal_adaptive_bits);
  }
}

TEST_CASE("mpeg4 file size follows FORMAT.md's layout, computed from the spec, not the encoder", "[mpeg4][size]") {
  const Motion& m = test::clip("02_03");
  for (int K : {0, 1, 15, 40}) {
    mpeg4::Params p;
    p.iframe_interval = K;
    const Encoded e = mpeg4::encode(m, p);
    const std::size_t n = static_cast<std::size_t>(m.frames()), dofs = static_cast<std::size_t>(m.dofs());
    const std::size_t S = K == 0 ? 1 : (n + static_cast<std::size_t>(K) - 1) / static_cast<std::size_t>(K);
    const std::size_t P = test::peek<std::uint32_t>(e.bytes, 56);
    INFO("K = " << K);
    CHECK(test::peek<std::uint32_t>(e.bytes, 52) == S);
    // 60 fixed + 5m layout + 6m ranges + 4S offsets + 4Sm I rows + P + 4 checksum
    CHECK(e.bytes.size() == 60 + 11 * dofs + 4 * S + 4 * S * dofs + P + 4);
    CHECK(e.size.header == 60 + 5 * dofs + 4 * S + 4 * S * dofs);
    CHECK(e.size.tables == 6 * dofs);
    CHECK(e.size.payload == P);
    CHECK(e.size.trailer == 4);
    // Segment offsets: first 0, non-decreasing, ≤ P; a lone I-frame segment (K = 1) has no bytes.
    const std::size_t offsets = 60 + 11 * dofs;
    std::uint32_t prev = 0;
    for (std::size_t s = 0; s < S; ++s) {
      const auto o = test::peek<std::uint32_t>(e.bytes, offsets + 4 * s);
      if (s == 0) CHECK(o == 0);
      CHECK(o >= prev);
      CHECK(o <= P);
      prev = o;
    }
    if (K == 1) CHECK(P == 0);
  }
}
