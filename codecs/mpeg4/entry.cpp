// Registers "mpeg4" (FBA arithmetic coder, the paper's baseline) and "mpeg4-fast" (range coder).
#include <fmt/format.h>

#include <string>

#include "codecs/codec.h"
#include "base/error.h"
#include "codecs/mpeg4/decode_traffic.h"
#include "codecs/mpeg4/mpeg4.h"

namespace bap {
namespace {

// "B", "B:I" (one bap_pred_scale index for every column) or "B:I0,I1,…" (one per column); each part is
// checked as an integer option of its own, so a bad part is refused in the registry's words.
void parse_bqp(const OptionValues& o, mpeg4::Params& p) {
  const std::string& text = o.text("bqp");
  const OptionSpec bqp = int_option("bqp", "", 1, 31, "");
  const OptionSpec index = int_option("bqp", "", 1, 31, "");
  auto part = [&](const OptionSpec& spec, const std::string& piece) {
    spec.check(o.codec(), piece);
    return std::stoi(piece);
  };
  const auto colon = text.find(':');
  p.bqp = part(bqp, text.substr(0, colon));
  p.scale_index.clear();
  if (colon == std::string::npos) return;
  const std::string rest = text.substr(colon + 1);
  std::size_t start = 0;
  while (true) {
    const auto comma = rest.find(',', start);
    p.scale_index.push_back(part(index, rest.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

mpeg4::Params params_from(const OptionValues& o, mpeg4::Backend backend) {
  mpeg4::Params p;
  p.backend = backend;
  if (o.given("bqp") && o.given("step"))
    throw UsageError(fmt::format("{}: --bqp and --step conflict: --bqp B[:I] sets the step (B × bap_pred_scale[I]); "
                                 "give one of them",
                                 o.codec()));
  p.step = o.integer("step");
  p.iframe_interval = o.integer("iframe");
  if (o.given("bqp")) parse_bqp(o, p);
  p.translation_unit = o.number("translation-unit");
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
  StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file) const override {
    return mpeg4::stream_info(bytes, file);
  }
  void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const override {
    mpeg4::decode(bytes, out, file);
  }
  std::size_t decode_working_bytes(std::span<const std::byte> bytes) const override {
    return mpeg4::decode_working_bytes(bytes, "<stream>");
  }
  std::unique_ptr<PoseSampler> sampler(std::span<const std::byte> bytes, const std::string& file) const override {
    return mpeg4::open_sampler(bytes, file);
  }
  std::string sample_cost() const override {
    return "O(t − I): from the last I-frame I ≤ t (adaptive models reset there); with iframe=0, from frame 0";
  }

 private:
  mpeg4::Params p_;
};

std::vector<OptionSpec> mpeg4_options() {
  return {int_option("step", "16", 1, 65535, "uniform quantizer step q in units (1e-5 rad; translation units)"),
          int_option("iframe", "0", 0, 1 << 30, "an I-frame every K frames; 0 = only the first"),
          text_option("bqp", "B[:I[,I...]]", "",
                      "MPEG-4 step: BQP × bap_pred_scale[I], B and each I in 1..31 (one index for all columns, or one per "
                      "column); not with --step"),
          number_option("translation-unit", "FLOAT", "1e-05", 1e-12, 1,
                        "integer unit of root translations, in length units")};
}

// The frontier sweeps the quantizer step: 1, 2, 4, … 4096; the main job's reduced grid every fourth power of 2.
std::vector<SweepDimension> mpeg4_sweep() {
  return {{"step", geometric_values(1, 4096, 2), geometric_values(4, 1024, 4)}};
}

CodecEntry mpeg4_entry(std::string name, std::string summary, std::string extension, std::uint32_t magic,
                       mpeg4::Backend backend) {
  CodecEntry e{std::move(name), std::move(summary), std::move(extension), magic, mpeg4_options(),
               [backend](const OptionValues& o) -> std::unique_ptr<Codec> {
                 return std::make_unique<Mpeg4Codec>(params_from(o, backend));
               }};
  e.frontier_sweep = mpeg4_sweep();
  e.count_traffic = [](std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) {
    return mpeg4::count_decode_traffic(bytes, out, file);
  };
  e.seed_options = {{}, {{"iframe", "3"}}, {{"step", "1"}}, {{"step", "2000"}, {"iframe", "2"}}, {{"bqp", "4:2"}},
                    {{"translation-unit", "0.01"}}};
  return e;
}

}  // namespace

CodecEntry mpeg4_codec_entry() {
  CodecEntry e =
      mpeg4_entry("mpeg4", "MPEG-4-style baseline: 1e-5 rad units, closed-loop prediction, step 16, FBA arithmetic coder",
                  ".m4b", mpeg4::kMagicFba, mpeg4::Backend::fba);
  // The paper's baseline: its file bytes are Table 2's budget (eq. 6 with f = S_mpeg4 / 4mn).
  StudyRow row;
  row.label = "mpeg4";
  row.title = "MPEG-4";
  row.table1 = row.budget = true;
  row.encode_timing = "mpeg4";
  row.choose = fixed_options({});
  e.study_rows = {std::move(row)};
  return e;
}

CodecEntry mpeg4_fast_codec_entry() {
  CodecEntry e = mpeg4_entry("mpeg4-fast", "the mpeg4 pipeline with a 32-bit range coder and Fenwick-tree models",
                             ".m4f", mpeg4::kMagicRange, mpeg4::Backend::range);
  StudyRow row;  // the same residuals range-coded: Table 2's modern decoder column
  row.label = "mpeg4-fast";
  row.title = "MPEG-4 fast (range coder)";
  row.reference = true;
  row.choose = fixed_options({});
  e.study_rows = {std::move(row)};
  return e;
}

}  // namespace bap
