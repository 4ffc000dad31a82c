// The encoder: lever-arm steps, the verified global scale, per-column models, the rANS streams.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "codecs/bounded/bounded.h"
#include "codecs/bounded/impl/allocation.h"
#include "codecs/bounded/impl/container.h"
#include "codecs/bounded/impl/models.h"
#include "codecs/bounded/impl/rans.h"
#include "codecs/bounded/impl/steps.h"
#include "codecs/bounded/impl/verified_steps.h"
#include "base/error.h"

namespace bap::bounded {
namespace {

using impl::ColumnModel;

void check_motion(const Motion& m) {
  impl::check_motion(m, "bounded-rans", impl::kMaxFrames, impl::kMaxDofs, impl::kMaxValues);
}

void check_params(const Params& p) {
  impl::check_max_error(p.max_error_cm, "bounded-rans");
  if (p.nd < 2 || p.nd > static_cast<int>(impl::kMaxFrames))
    throw UsageError(fmt::format("bounded-rans: nd {} must be ≥ 2", p.nd));
}

// The shared verified scale, its figures copied into the report.
impl::VerifiedSteps choose_steps(const Motion& m, const Params& p, EncodeReport& rep) {
  impl::ScaleReport sr;
  impl::VerifiedSteps s = impl::verified_steps(m, p.max_error_cm, p.verify, "bounded-rans", sr);
  rep.bound_scale = sr.bound_scale;
  rep.final_scale = sr.final_scale;
  rep.bound_cm = sr.bound_cm;
  rep.measured_max_cm = sr.measured_max_cm;
  rep.search_steps = sr.search_steps;
  return s;
}

// Cost in bits of coding these zigzagged residuals with model `mi` and b low bits.
struct Choice {
  double bits = std::numeric_limits<double>::infinity();
  int model = 0, low_bits = 0;
};

Choice best_model(const std::vector<std::uint32_t>& z) {
  const auto& models = impl::models();
  Choice best;
  std::vector<std::uint32_t> hist;
  for (int b = 0; b <= impl::kMaxLowBits; ++b) {
    hist.assign(impl::kMaxAlphabet + 1, 0);
    double escape_bits = 0;  // varint bits of values beyond every alphabet
    std::uint32_t top = 0;
    for (std::uint32_t v : z) {
      const std::uint32_t h = v >> b;
      if (h < static_cast<std::uint32_t>(impl::kMaxAlphabet)) {
        ++hist[h];
        top = std::max(top, h);
      } else {
        ++hist[impl::kMaxAlphabet];
        escape_bits += 8.0 * impl::varint_bytes(h);
      }
    }
    for (int mi = 0; mi < impl::kModels; ++mi) {
      const impl::Model& md = models[static_cast<std::size_t>(mi)];
      const auto A = static_cast<std::uint32_t>(md.alphabet);
      double bits = static_cast<double>(z.size()) * b;
      const double esc = md.cost[A];
      for (std::uint32_t h = 0; h <= top; ++h) {
        if (!hist[h]) continue;
        bits += hist[h] * (h < A ? md.cost[h] : esc + 8.0 * impl::varint_bytes(h));
      }
      bits += hist[impl::kMaxAlphabet] * esc + escape_bits;
      if (bits < best.bits) best = {bits, mi, b};
    }
  }
  return best;
}

double order0(const std::vector<std::uint32_t>& z) {
  std::map<std::uint32_t, std::size_t> h;
  for (std::uint32_t v : z) ++h[v];
  double bits = 0;
  for (const auto& [v, c] : h) bits -= static_cast<double>(c) * std::log2(static_cast<double>(c) / static_cast<double>(z.size()));
  return bits;
}

void put_varint(std::vector<std::byte>& out, std::uint32_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<std::byte>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<std::byte>(v));
}

}  // namespace

MotionMatrix reconstruct(const Motion& m, const Params& p) {
  check_params(p);
  check_motion(m);
  EncodeReport rep;
  return choose_steps(m, p, rep).recon;
}

Encoded encode(const Motion& m, const Params& p, EncodeReport* report) {
  check_params(p);
  check_motion(m);
  EncodeReport rep;
  if (report) rep.keep_residuals = report->keep_residuals;
  const impl::VerifiedSteps s = choose_steps(m, p, rep);
  const auto n = static_cast<std::uint32_t>(m.frames()), cols = static_cast<std::uint32_t>(m.dofs());
  std::vector<std::int32_t> k;
  MotionMatrix recon;
  impl::quantize(m.X, s.steps.step, recon, &k);

  impl::Header h;
  static_cast<impl::StreamHead&>(h) = impl::head_of(m, p.max_error_cm, s.steps.base);
  h.nd = static_cast<std::uint32_t>(std::min<std::int64_t>(p.nd, n));
  h.segments = impl::segment_count(n, h.nd);
  h.step_code = s.steps.code;

  const auto& models = impl::models();
  std::vector<std::byte> payload;
  std::size_t model_bytes = 0;
  std::vector<std::uint32_t> z1, z2;
  std::vector<ColumnModel> cm(cols);
  std::vector<std::uint32_t> z_all;  // residuals of the segment, decode order
  for (std::uint32_t sg = 0; sg < h.segments; ++sg) {
    const std::uint32_t f = h.first_frame(sg), e = h.end_frame(sg);
    const std::uint32_t rows = e - f;
    auto K = [&](std::uint32_t t, std::uint32_t c) { return std::int64_t{k[std::size_t{t} * cols + c]}; };
    // Each column's predictor and model for this segment. Row f+1 predicts from row f in both.
    for (std::uint32_t c = 0; c < cols; ++c) {
      z1.clear();
      z2.clear();
      for (std::uint32_t t = f + 1; t < e; ++t) {
        const std::int64_t k1 = K(t - 1, c), k2 = t >= f + 2 ? K(t - 2, c) : k1;
        z1.push_back(impl::zigzag(K(t, c) - k1));
        z2.push_back(impl::zigzag(K(t, c) - (2 * k1 - k2)));
      }
      const Choice c1 = best_model(z1), c2 = best_model(z2);
      const bool use2 = p.predictor == Predictor::order2 || (p.predictor == Predictor::automatic && c2.bits < c1.bits);
      const Choice& ch = use2 ? c2 : c1;
      rep.coded_bits += ch.bits;
      rep.order0_bits += order0(use2 ? z2 : z1);
      cm[c] = {static_cast<std::uint8_t>(ch.model), static_cast<std::uint8_t>(ch.low_bits), use2};
      rep.order2_columns += use2;
      ++rep.columns;
    }
    const std::size_t seg_start = payload.size();
    for (std::uint32_t c = 0; c < cols; ++c) {
      const std::uint16_t v = cm[c].pack();
      payload.push_back(static_cast<std::byte>(v & 0xff));
      payload.push_back(static_cast<std::byte>(v >> 8));
    }
    model_bytes += 2 * cols;
    // Raw stream: the first row, then every escaped high part in decode order.
    const std::size_t raw_start = payload.size();
    for (std::uint32_t c = 0; c < cols; ++c) put_varint(payload, impl::zigzag(K(f, c)));
    z_all.clear();
    for (std::uint32_t t = f + 1; t < e; ++t)
      for (std::uint32_t c = 0; c < cols; ++c) {
        const std::int64_t k1 = K(t - 1, c), k2 = t >= f + 2 ? K(t - 2, c) : k1;
        const std::int64_t pred = cm[c].order2 ? 2 * k1 - k2 : k1;
        const std::uint32_t z = impl::zigzag(K(t, c) - pred);
        z_all.push_back(z);
        const std::uint32_t hi = z >> cm[c].low_bits;
        if (hi >= static_cast<std::uint32_t>(models[cm[c].model].alphabet)) {
          put_varint(payload, hi);
          ++rep.escapes;
        }
      }
    if (rep.keep_residuals) rep.residuals.insert(rep.residuals.end(), z_all.begin(), z_all.end());
    h.raw_bytes.push_back(static_cast<std::uint32_t>(payload.size() - raw_start));
    const std::size_t rans_start = payload.size();
    if (rows > 1) {
      impl::RansEncoder enc;
      // Decode order within a group of kLanes values (one a lane): every high part, then every low part.
      // The encoder walks it backwards.
      const std::size_t count = z_all.size();
      for (std::size_t g = (count - 1) / impl::kLanes * impl::kLanes;; g -= impl::kLanes) {
        const std::size_t n_g = std::min<std::size_t>(impl::kLanes, count - g);
        for (std::size_t l = n_g; l-- > 0;) {
          const std::size_t i = g + l;
          const int b = cm[i % cols].low_bits, shift = impl::kProbBits - b;
          if (b > 0) enc.put(static_cast<int>(l), (z_all[i] & ((1u << b) - 1)) << shift, 1u << shift, impl::kProbBits);
        }
        for (std::size_t l = n_g; l-- > 0;) {
          const std::size_t i = g + l;
          const impl::Model& md = models[cm[i % cols].model];
          const std::uint32_t hi = std::min<std::uint32_t>(z_all[i] >> cm[i % cols].low_bits, static_cast<std::uint32_t>(md.alphabet));
          enc.put(static_cast<int>(l), md.start[hi], md.freq[hi], impl::kProbBits);
        }
        if (g == 0) break;
      }
      enc.finish(payload);
    }
    h.rans_bytes.push_back(static_cast<std::uint32_t>(payload.size() - rans_start));
    (void)seg_start;
  }
  if (payload.size() > 0xFFFFFFF0u) throw UsageError("bounded-rans: payload above 4 GiB");
  h.payload_bytes = static_cast<std::uint32_t>(payload.size());
  if (report) *report = rep;
  return impl::write_container(h, payload, model_bytes);
}

}  // namespace bap::bounded
