// Registers "mpeg4" (FBA arithmetic coder, the paper's baseline) and "mpeg4-fast" (range coder).
#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "codecs/codec.h"
#include "codecs/common/error.h"
#include "codecs/common/option_value.h"
#include "codecs/mpeg4/mpeg4.h"

namespace bap {
namespace {

// "B", "B:I" (one bap_pred_scale index for every column) or "B:I0,I1,…" (one per column).
void parse_bqp(const std::string& text, mpeg4::Params& p) {
  const auto colon = text.find(':');
  p.bqp = parse_int_option("mpeg4", "bqp", text.substr(0, colon));
  p.scale_index.clear();
  if (colon == std::string::npos) return;
  const std::string rest = text.substr(colon + 1);
  std::size_t start = 0;
  while (true) {
    const auto comma = rest.find(',', start);
    p.scale_index.push_back(parse_int_option("mpeg4", "bqp", rest.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

mpeg4::Params parse_options(const CodecOptions& opt, mpeg4::Backend backend) {
  mpeg4::Params p;
  p.backend = backend;
  for (const auto& [key, value] : opt) {
    if (key == "step")
      p.step = parse_int_option("mpeg4", key, value);
    else if (key == "iframe")
      p.iframe_interval = parse_int_option("mpeg4", key, value);
    else if (key == "bqp")
      parse_bqp(value, p);
    else if (key == "translation-unit")
      p.translation_unit = parse_double_option("mpeg4", key, value);
    else
      throw UsageError(fmt::format("mpeg4: unknown option '{}' (known: step, iframe, bqp, translation-unit)", key));
  }
  mpeg4::column_steps(p, p.scale_index.size() > 1 ? p.scale_index.size() : 1);  // validates early
  return p;
}

class Mpeg4Codec final : public Codec {
 public:
  explicit Mpeg4Codec(mpeg4::Params p) : p_(std::move(p)) {}
  std::string name() const override { return p_.backend == mpeg4::Backend::fba ? "mpeg4" : "mpeg4-fast"; }
  std::string describe() const override {
    std::string q;
    if (p_.bqp == 0) {
      q = fmt::format("step={}", p_.step);
    } else {
      q = fmt::format("bqp={} scale_index=", p_.bqp);
      if (p_.scale_index.empty()) q += "1";
      for (std::size_t i = 0; i < p_.scale_index.size(); ++i) q += fmt::format("{}{}", i ? "," : "", p_.scale_index[i]);
    }
    return fmt::format("{} iframe={} unit=1e-5rad translation-unit={:g} coder={}", q,
                       p_.iframe_interval ? std::to_string(p_.iframe_interval) : std::string("first-only"),
                       p_.translation_unit, p_.backend == mpeg4::Backend::fba ? "fba-arith16" : "range32-fenwick");
  }
  Encoded encode(const Motion& m) const override { return mpeg4::encode(m, p_); }
  std::vector<std::string> encode_report(const Motion& m) const override {
    mpeg4::CodingStats st;
    const Encoded e = mpeg4::encode(m, p_, &st);
    const double bytes = static_cast<double>(e.size.payload);
    return {fmt::format("coder  payload {} bytes; ideal adaptive code length {:.0f} bytes (payload / ideal = {:.4f})",
                        e.size.payload, st.ideal_adaptive_bits / 8, bytes / (st.ideal_adaptive_bits / 8)),
            fmt::format("order0 {:.0f} bytes per-column order-0 entropy of the quantized residuals ({:.0f} bytes pooled, "
                        "{:.3f} bit/symbol); adaptation costs {:+.1f}%",
                        st.order0_bits / 8, st.order0_bits_pooled / 8,
                        st.symbols ? st.order0_bits_pooled / static_cast<double>(st.symbols) : 0.0,
                        (st.ideal_adaptive_bits / st.order0_bits - 1) * 100),
            fmt::format("alphab {} symbols coded, {} escapes, largest column alphabet {}", st.symbols, st.escapes,
                        st.max_alphabet)};
  }
  StreamInfo probe(std::span<const std::byte> bytes, const std::string& file) const override {
    return mpeg4::probe(bytes, file);
  }
  void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const override {
    mpeg4::decode(bytes, out, file);
  }
  std::size_t decode_working_bytes(std::span<const std::byte> bytes) const override {
    return mpeg4::decode_working_bytes(bytes, "<stream>");
  }

 private:
  mpeg4::Params p_;
};

std::vector<OptionDoc> mpeg4_options() {
  return {{"step", "INT", "16", "uniform quantizer step q in units (1e-5 rad; translation units), 1..65535"},
          {"iframe", "INT", "0", "an I-frame every K frames; 0 = only the first"},
          {"bqp", "B[:I[,I...]]", "", "MPEG-4 step: BQP × bap_pred_scale[I] (one index for all columns, or one per column)"},
          {"translation-unit", "FLOAT", "1e-05", "integer unit of root translations, in length units"}};
}

// The frontier sweeps the quantizer step: 1, 2, 4, … 4096; the main job's reduced grid every fourth power of 2.
std::vector<CodecOptions> mpeg4_frontier_grid(bool reduced) {
  std::vector<CodecOptions> g;
  if (reduced) {
    for (int step : {4, 16, 64, 256, 1024}) g.push_back({{"step", std::to_string(step)}});
  } else {
    for (int step = 1; step <= 4096; step *= 2) g.push_back({{"step", std::to_string(step)}});
  }
  return g;
}

}  // namespace

CodecEntry mpeg4_codec_entry() {
  return {"mpeg4", "MPEG-4-style baseline: 1e-5 rad units, closed-loop prediction, step 16, FBA arithmetic coder",
          ".m4b", mpeg4::kMagicFba,
          [](const CodecOptions& opt) -> std::unique_ptr<Codec> {
            return std::make_unique<Mpeg4Codec>(parse_options(opt, mpeg4::Backend::fba));
          },
          mpeg4_options(), mpeg4_frontier_grid};
}

CodecEntry mpeg4_fast_codec_entry() {
  return {"mpeg4-fast", "the mpeg4 pipeline with a 32-bit range coder and Fenwick-tree models", ".m4f",
          mpeg4::kMagicRange,
          [](const CodecOptions& opt) -> std::unique_ptr<Codec> {
            return std::make_unique<Mpeg4Codec>(parse_options(opt, mpeg4::Backend::range));
          },
          mpeg4_options(), mpeg4_frontier_grid};
}

}  // namespace bap
