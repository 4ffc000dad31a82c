// The counting decoders against counts computed independently: from the stream header and the
// encoder's own quantized residuals, never from the decoder under test.
#include <catch2/catch.hpp>

#include <bit>
#include <cstring>

#include "codecs/bapindex/bapindex.h"
#include "codecs/bapindex/decode_traffic.h"
#include "codecs/codec.h"
#include "codecs/motion/io.h"
#include "codecs/motion/resample.h"
#include "codecs/mpeg4/decode_traffic.h"
#include "codecs/mpeg4/impl/container.h"
#include "codecs/mpeg4/mpeg4.h"
#include "energy/bus_model.h"
#include "tests/test_data.h"

using namespace bap;

namespace {

Motion jog33() { return resample(read_motion(test::data_file("02_03.amc")), 33); }

template <class T>
T field(const std::vector<std::byte>& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

}  // namespace

TEST_CASE("BAP-Indexing traffic: one index load, one 4-byte table entry and one output float per value", "[traffic]") {
  const Motion m = jog33();
  for (const bool pack : {false, true}) {
    bapindex::Params p;
    p.fdf = 6;
    p.bits = pack ? 6 : 8;
    p.nd = 20;
    p.pack = pack;
    const Encoded e = bapindex::encode(m, p);
    // The header, read here by offset (FORMAT.md): n @8, m @12, FDF @16, nd @20, b @24.
    const std::uint64_t n = field<std::uint32_t>(e.bytes, 8), cols = field<std::uint32_t>(e.bytes, 12);
    const std::uint64_t fdf = field<std::uint32_t>(e.bytes, 16), nd = field<std::uint32_t>(e.bytes, 20);
    const std::uint64_t b = static_cast<std::uint8_t>(e.bytes[24]);
    REQUIRE(n == static_cast<std::uint64_t>(m.frames()));
    const std::uint64_t indexed = (n - 1) * (cols - fdf);
    const std::uint64_t segments = (n - 1 + nd - 1) / nd;
    const DecodeTraffic t = bapindex::count_decode_traffic(e.bytes, "jog");
    INFO("pack " << pack);
    CHECK(t.frames == n);
    CHECK(t.values == n * cols);
    CHECK(t.index_bytes_read == indexed * (pack ? 4 : 1));  // packed: a 4-byte word per index
    CHECK(t.table_bytes_read == indexed * 4 + segments * (4u << b));  // lookups + the finiteness check
    CHECK(t.output_bytes_written == 4 * n * cols);
    CHECK(t.state_bytes_read == indexed * 4);  // the previous row's value each index adds to
    CHECK(t.table_bytes_written == 0);
    CHECK(t.symbols == 0);
    // checksum pass over the file, the header fields, I, the segment words and the float columns
    CHECK(t.stream_bytes_read == e.bytes.size() + 60 + 4 * cols + 4 * segments + 4 * (n - 1) * fdf);
  }
}

TEST_CASE("MPEG-4 traffic: the linear search compares symbol + 1 entries per value", "[traffic]") {
  const Motion m = jog33();
  mpeg4::Params p;
  p.iframe_interval = 15;
  const Encoded e = mpeg4::encode(m, p);
  const mpeg4::impl::Header h = mpeg4::impl::parse_header(e.bytes, "jog");
  // The symbols from the encoder's quantized residuals and the header's ranges.
  const mpeg4::Quantized q = mpeg4::quantize(m, p);
  std::uint64_t coded = 0, steps = 0, alphabet = 0;
  for (Eigen::Index t = 0; t < q.frames; ++t) {
    if (q.is_iframe(t)) continue;
    for (Eigen::Index c = 0; c < q.dofs; ++c) {
      const std::int64_t sym = std::int64_t{q.residual[static_cast<std::size_t>(t * q.dofs + c)]} - h.range_min[c];
      const std::int64_t s = sym >= 0 && sym < h.range_size[c] ? sym : h.range_size[c];  // else the escape
      steps += static_cast<std::uint64_t>(s) + 1;
      alphabet += h.range_size[c] + 1u;
      ++coded;
    }
  }
  REQUIRE(coded == (h.frames - h.segments) * std::uint64_t{h.dofs});
  MotionMatrix out(m.frames(), m.dofs()), ref(m.frames(), m.dofs());
  const DecodeTraffic t = mpeg4::count_decode_traffic(e.bytes, out, "jog");
  mpeg4::decode(e.bytes, ref, "jog");
  CHECK(std::memcmp(out.data(), ref.data(), sizeof(float) * static_cast<std::size_t>(ref.size())) == 0);
  CHECK(t.symbols == coded);
  CHECK(t.search_steps == steps);
  CHECK(t.alphabet_sum == alphabet);
  CHECK(t.output_bytes_written == 4 * std::uint64_t(h.frames) * h.dofs);
  // Per symbol the search reads steps + 1 entries (cum[0] too) and the update rewrites symbol + 1:
  // at least 2·steps·2 bytes read, and halvings only add.
  CHECK(t.table_bytes_read >= (2 * steps + coded) * 2);
  CHECK(t.table_bytes_written >= steps * 2);

  // The range coder: the Fenwick descent compares at most ⌊log2 K⌋ + 1 entries per symbol.
  p.backend = mpeg4::Backend::range;
  const Encoded f = mpeg4::encode(m, p);
  const DecodeTraffic r = mpeg4::count_decode_traffic(f.bytes, out, "jog fast");
  mpeg4::decode(f.bytes, ref, "jog fast");
  CHECK(std::memcmp(out.data(), ref.data(), sizeof(float) * static_cast<std::size_t>(ref.size())) == 0);
  CHECK(r.symbols == coded);
  std::uint64_t bound = 0;
  for (Eigen::Index t = 0; t < q.frames; ++t)
    if (!q.is_iframe(t))
      for (Eigen::Index c = 0; c < q.dofs; ++c) bound += static_cast<std::uint64_t>(std::bit_width(h.range_size[c] + 1u));
  CHECK(r.search_steps <= bound);
  CHECK(r.search_steps * 10 < t.search_steps);  // far fewer than the linear search
}

TEST_CASE("the bus model's BUS_cm is the counted reads and writes", "[traffic][bus]") {
  const Motion m = jog33();
  const Encoded e = find_codec("bapindex").create({{"fdf", "0"}, {"nd", "47"}})->encode(m);
  MotionMatrix out(m.frames(), m.dofs());
  REQUIRE(find_codec("bapindex").count_traffic);
  const DecodeTraffic t = find_codec("bapindex").count_traffic(e.bytes, out, "jog");
  CHECK_FALSE(find_codec("zfp").count_traffic);  // a codec without a counting decoder says so
  const BusBytes b = bus_bytes(e.bytes.size(), t, static_cast<std::uint64_t>(m.frames() * m.dofs()));
  CHECK(b.cm == t.bytes_read() + t.bytes_written());
  CHECK(b.mg == 4 * static_cast<std::uint64_t>(m.frames() * m.dofs()));
  BusProfile prof;
  prof.name = "test";
  prof.cm_pJ_per_byte = 100;
  const BusEnergy be = bus_energy(b, prof);
  CHECK(be.cm_mJ == Approx(static_cast<double>(b.cm) * 100e-9));
  CHECK(be.provenance.detail.find("counted by counting decoder codecs/bapindex/decode_traffic.cpp") != std::string::npos);
}
