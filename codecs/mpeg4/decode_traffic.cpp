#include "codecs/mpeg4/decode_traffic.h"

#include <fmt/format.h>

#include <bit>
#include <cstring>

#include "codecs/common/error.h"
#include "codecs/entropy/fba_coder.h"
#include "codecs/entropy/range_coder.h"
#include "codecs/mpeg4/impl/container.h"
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

struct Columns {
  std::vector<std::int64_t> recon;
  std::vector<std::int32_t> step, min, escape;
  std::vector<double> factor;
};

// Per value: recon (i64) read and written, step/min/escape (i32) and factor (f64) read, one float out.
constexpr std::uint64_t kStateRead = 8 + 4 + 4 + 4 + 8, kStateWritten = 8;

template <class Decoder>
void decode_segment(Decoder& d, const impl::Header& h, Columns& col, std::uint32_t first, std::uint32_t end,
                    MotionMatrix& out, const std::string& file, std::size_t segment_at, DecodeTraffic& t) {
  const std::size_t m = h.dofs;
  float* row = out.data() + std::size_t{first} * m;
  for (std::uint32_t r = first + 1; r < end; ++r) {
    row += m;
    d.begin_frame();
    for (std::size_t c = 0; c < m; ++c) {
      const int s = d.symbol(c);
      std::int64_t level;
      if (s != col.escape[c]) {
        level = std::int64_t{s} + col.min[c];
      } else {
        level = impl::unzigzag(d.raw());
        if (std::abs(col.recon[c] + level * col.step[c]) > (std::int64_t{1} << 31))
          throw InputError::at_byte(file, segment_at, fmt::format("frame {} column {}: escaped value out of range", r, c));
      }
      col.recon[c] += level * col.step[c];
      row[c] = impl::from_units(col.recon[c], col.factor[c]);
    }
    t.state_bytes_read += m * kStateRead;
    t.state_bytes_written += m * kStateWritten;
    t.output_bytes_written += m * 4;
    d.end_frame();
  }
  d.finish();
}

}  // namespace

DecodeTraffic count_decode_traffic(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) {
  const impl::Header h = impl::parse_header(bytes, file);
  if (out.rows() != static_cast<Eigen::Index>(h.frames) || out.cols() != static_cast<Eigen::Index>(h.dofs))
    throw UsageError(fmt::format("mpeg4: output is {}×{} but {} holds {}×{}", out.rows(), out.cols(), file, h.frames,
                                 h.dofs));
  DecodeTraffic t;
  t.method = "counting decoder codecs/mpeg4/decode_traffic.cpp";
  t.frames = h.frames;
  t.values = std::uint64_t{h.frames} * h.dofs;
  // parse_header reads every header field and runs the checksum over the body: the whole file once,
  // plus the header fields; the payload is read once more by the bit reader, the intra rows once.
  t.stream_bytes_read = bytes.size() + h.intra_offset + h.payload_bytes;
  const std::size_t m = h.dofs;
  Columns col;
  col.recon.resize(m);
  col.step.assign(h.step.begin(), h.step.end());
  col.min.assign(h.range_min.begin(), h.range_min.end());
  col.escape.assign(h.range_size.begin(), h.range_size.end());
  col.factor.resize(m);
  std::vector<int> symbols(m);
  for (std::size_t c = 0; c < m; ++c) {
    col.factor[c] = impl::from_unit_factor(h.rotation[c], h.angle_unit_rad, h.translation_unit);
    symbols[c] = h.range_size[c] + 1;
  }
  fba::ModelSet fba_models;
  rc::ModelSet rc_models;
  std::uint64_t model_entries = 0;  // written by each reset
  for (int k : symbols) model_entries += h.backend == Backend::fba ? std::uint64_t(k) + 1 : 2 * std::uint64_t(k) + 1;
  if (h.backend == Backend::fba)
    fba_models = fba::ModelSet(symbols);
  else
    rc_models = rc::ModelSet(symbols);

  for (std::uint32_t s = 0; s < h.segments; ++s) {
    const std::uint32_t first = h.segment_first_frame(s), end = h.segment_end_frame(s);
    const std::byte* intra = bytes.data() + h.intra_offset + std::size_t{s} * m * 4;
    float* row = out.data() + std::size_t{first} * m;
    for (std::size_t c = 0; c < m; ++c) {
      std::int32_t u;
      std::memcpy(&u, intra + c * 4, 4);
      col.recon[c] = u;
      row[c] = impl::from_units(u, col.factor[c]);
    }
    t.stream_bytes_read += m * 4;
    t.state_bytes_written += m * 8;
    t.output_bytes_written += m * 4;
    const std::size_t at = h.payload_offset + h.segment_offset[s];
    const auto segment = bytes.subspan(at, h.segment_bytes(s));
    if (end - first - 1 == 0) {
      if (!segment.empty()) throw InputError::at_byte(file, at, fmt::format("segment {} holds one I-frame but has payload", s));
      continue;
    }
    t.table_bytes_written += model_entries * kEntry;  // reset_all
    if (h.backend == Backend::fba) {
      fba_models.reset_all();
      CountingFba d{fba_models, fba::Decoder(segment, file, at), t};
      decode_segment(d, h, col, first, end, out, file, at, t);
    } else {
      rc_models.reset_all();
      CountingRange d{rc_models, rc::Decoder(segment, file, at), t};
      decode_segment(d, h, col, first, end, out, file, at, t);
    }
  }
  return t;
}

}  // namespace bap::mpeg4
