#include "codecs/mpeg4/decode_traffic.h"

#include <fmt/format.h>

#include <bit>
#include <cstring>

#include "base/error.h"
#include "codecs/entropy/fba_coder.h"
#include "codecs/entropy/range_coder.h"
#include "codecs/mpeg4/impl/container.h"
#include "codecs/mpeg4/impl/decode_loop.h"
#include "codecs/mpeg4/impl/units.h"
#include "codecs/mpeg4/mpeg4.h"

namespace bap::mpeg4 {
namespace {

constexpr std::uint64_t kEntry = 2;  // both coders keep u16 model entries

// FBA: cum[0] (the total), then the linear search compares cum[1..s+1]; the update adds 1 to
// cum[0..s], after halving all entries when the total reached its limit.
struct CountingFba {
  fba::ModelSet& models;
  fba::Decoder dec;
  DecodeTraffic& t;
  void begin_frame() { dec.begin_frame(); }
  int symbol(std::size_t c) {
    fba::ModelRef model = models[c];
    const bool halves = model.total() >= fba::kMaxFrequency;
    const int s = dec.decode(model);
    const auto k = static_cast<std::uint64_t>(s);
    t.search_steps += k + 1;
    t.table_bytes_read += (k + 2) * kEntry;
    if (halves) {
      t.table_bytes_read += static_cast<std::uint64_t>(model.symbols()) * kEntry;
      t.table_bytes_written += static_cast<std::uint64_t>(model.symbols()) * kEntry;
    }
    t.table_bytes_read += (k + 1) * kEntry;
    t.table_bytes_written += (k + 1) * kEntry;
    ++t.symbols;
    t.alphabet_sum += static_cast<std::uint64_t>(model.symbols());
    return s;
  }
  std::uint32_t raw() {
    std::uint32_t z = 0;
    for (int i = 0; i < 4; ++i) z = (z << 8) | dec.decode_uniform_byte();
    return z;
  }
  void end_frame() { dec.end_frame(); }
  void finish() { dec.finish(); }
};

std::uint64_t popcount(int v) { return static_cast<std::uint64_t>(std::popcount(static_cast<unsigned>(v))); }

// Range coder: total() walks the Fenwick tree (popcount(K) entries); find() descends it, reading
// tree[next] wherever next ≤ K; then freq[s]; update reads the total again, bumps freq[s] and the
// tree entries above s (halving rewrites freq and rebuilds the tree first).
struct CountingRange {
  rc::ModelSet& models;
  rc::Decoder dec;
  DecodeTraffic& t;
  void begin_frame() {}
  int symbol(std::size_t c) {
    rc::ModelRef model = models[c];
    const int K = model.symbols();
    const bool halves = model.total() >= rc::kMaxTotal;
    const int s = dec.decode(model);
    std::uint64_t reads = popcount(K);  // total()
    for (int step = static_cast<int>(std::bit_floor(static_cast<unsigned>(K))); step > 0; step >>= 1) {
      const int next = (s & ~(2 * step - 1)) + step;  // the descent's position before this step, plus step
      if (next <= K) {
        ++reads;
        ++t.search_steps;
      }
    }
    reads += 1 + popcount(K);  // freq[s], then total() in update
    std::uint64_t writes = 1;  // ++freq[s]
    reads += 1;
    if (halves) {
      reads += 2 * static_cast<std::uint64_t>(K);   // freq, then tree rebuild
      writes += 2 * static_cast<std::uint64_t>(K);
    }
    for (int i = s + 1; i <= K; i += i & -i) {
      ++reads;
      ++writes;
    }
    t.table_bytes_read += reads * kEntry;
    t.table_bytes_written += writes * kEntry;
    ++t.symbols;
    t.alphabet_sum += static_cast<std::uint64_t>(model.symbols());
    return s;
  }
  std::uint32_t raw() {
    const std::uint32_t hi = dec.decode_raw16();
    return (hi << 16) | dec.decode_raw16();
  }
  void end_frame() {}
  void finish() { dec.finish(); }
};

// Per value: recon (i64) read and written, step/min/escape (i32) and factor (f64) read, one float out.
constexpr std::uint64_t kStateRead = 8 + 4 + 4 + 4 + 8, kStateWritten = 8;

struct Counting {
  DecodeTraffic& t;
  std::uint64_t model_entries;  // written by each reset
  CountingFba fba(fba::ModelSet& models, fba::Decoder dec) { return {models, std::move(dec), t}; }
  CountingRange range(rc::ModelSet& models, rc::Decoder dec) { return {models, std::move(dec), t}; }
  void intra_row(std::size_t m) {
    t.stream_bytes_read += m * 4;
    t.state_bytes_written += m * 8;
    t.output_bytes_written += m * 4;
  }
  void models_reset() { t.table_bytes_written += model_entries * kEntry; }
  void p_frame(std::size_t m) {
    t.state_bytes_read += m * kStateRead;
    t.state_bytes_written += m * kStateWritten;
    t.output_bytes_written += m * 4;
  }
};

}  // namespace

DecodeTraffic count_decode_traffic(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) {
  const impl::Header h = impl::parse_header(bytes, file);
  impl::check_output_shape(h, out, file);
  DecodeTraffic t;
  t.method = "counting decoder codecs/mpeg4/decode_traffic.cpp";
  t.frames = h.frames;
  t.values = std::uint64_t{h.frames} * h.dofs;
  // parse_header reads every header field and runs the checksum over the body: the whole file once,
  // plus the header fields; the payload is read once more by the bit reader, the intra rows once.
  t.stream_bytes_read = bytes.size() + h.intra_offset + h.payload_bytes;
  Counting counting{t, 0};
  for (std::uint16_t size : h.range_size) {
    const std::uint64_t k = std::uint64_t{size} + 1;
    counting.model_entries += h.backend == Backend::fba ? k + 1 : 2 * k + 1;
  }
  impl::decode_stream(bytes, h, out, file, counting);
  return t;
}

}  // namespace bap::mpeg4
