// Registers "bounded-rans": a guaranteed max joint error, decoded by a table walk.
#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "codecs/bounded/bounded.h"
#include "codecs/codec.h"
#include "codecs/common/error.h"
#include "codecs/common/option_value.h"

namespace bap {
namespace {

bounded::Params parse_options(const CodecOptions& opt) {
  bounded::Params p;
  for (const auto& [key, value] : opt) {
    if (key == "max-error") {
      p.max_error_cm = parse_double_option("bounded-rans", key, value);
    } else if (key == "nd") {
      p.nd = parse_int_option("bounded-rans", key, value);
    } else if (key == "predictor") {
      if (value == "auto") p.predictor = bounded::Predictor::automatic;
      else if (value == "1") p.predictor = bounded::Predictor::order1;
      else if (value == "2") p.predictor = bounded::Predictor::order2;
      else throw UsageError(fmt::format("bounded-rans: predictor '{}' is not auto, 1 or 2", value));
    } else if (key == "verify") {
      const int v = parse_int_option("bounded-rans", key, value);
      if (v != 0 && v != 1) throw UsageError("bounded-rans: verify is 0 or 1");
      p.verify = v == 1;
    } else if (key == "decoder") {
      if (value == "auto") p.decoder = bounded::DecodePath::automatic;
      else if (value == "scalar") p.decoder = bounded::DecodePath::scalar;
      else if (value == "avx2") p.decoder = bounded::DecodePath::avx2;
      else if (value == "avx512") p.decoder = bounded::DecodePath::avx512;
      else throw UsageError(fmt::format("bounded-rans: decoder '{}' is not auto, scalar, avx2 or avx512", value));
      if (!bounded::decode_path_supported(p.decoder))
        throw UsageError(fmt::format("bounded-rans: decoder={} needs an instruction set this CPU lacks", value));
    } else {
      throw UsageError(
          fmt::format("bounded-rans: unknown option '{}' (known: max-error, nd, predictor, verify, decoder)", key));
    }
  }
  if (!(p.max_error_cm >= 1e-4 && p.max_error_cm <= 1000))
    throw UsageError(fmt::format("bounded-rans: max-error {} cm must be in [0.0001, 1000]", p.max_error_cm));
  if (p.nd < 2) throw UsageError(fmt::format("bounded-rans: nd {} must be ≥ 2", p.nd));
  return p;
}

class BoundedCodec final : public Codec {
 public:
  explicit BoundedCodec(bounded::Params p) : p_(p) {}
  std::string name() const override { return "bounded-rans"; }
  std::string describe() const override {
    const char* pred = p_.predictor == bounded::Predictor::automatic ? "auto"
                       : p_.predictor == bounded::Predictor::order1  ? "1"
                                                                     : "2";
    return fmt::format("max-error={:g}cm nd={} predictor={} verify={} coder=rans11x16{}", p_.max_error_cm, p_.nd, pred,
                       p_.verify ? 1 : 0,
                       p_.decoder == bounded::DecodePath::automatic
                           ? ""
                           : fmt::format(" decoder={}", bounded::decode_path_name(p_.decoder)));
  }
  Encoded encode(const Motion& m) const override { return bounded::encode(m, p_); }
  std::vector<std::string> encode_report(const Motion& m) const override {
    bounded::EncodeReport r;
    const Encoded e = bounded::encode(m, p_, &r);
    return {fmt::format("bound  target {:g} cm; measured max {:.4f} cm; analytic bound at the written steps {:.4f} cm",
                        p_.max_error_cm, r.measured_max_cm, r.bound_cm),
            fmt::format("scale  verified step scale {:.4g} = {:.2f}× the bound-only scale ({} FK evaluations)",
                        r.final_scale, r.final_scale / r.bound_scale, r.search_steps),
            fmt::format("model  {} of {} column-segments predict at order 2; {} escapes; {} bytes of models",
                        r.order2_columns, r.columns, r.escapes, e.size.tables),
            fmt::format("coder  {:.0f} bytes of residual code; their order-0 entropy with free tables {:.0f} bytes",
                        r.coded_bits / 8, r.order0_bits / 8)};
  }
  StreamInfo probe(std::span<const std::byte> bytes, const std::string& file) const override {
    return bounded::probe(bytes, file);
  }
  void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const override {
    bounded::decode(bytes, out, file, p_.decoder);
  }
  std::size_t decode_working_bytes(std::span<const std::byte> bytes) const override {
    return bounded::decode_working_bytes(bytes, "<stream>");
  }

 private:
  bounded::Params p_;
};

}  // namespace

CodecEntry bounded_rans_codec_entry() {
  CodecEntry e{"bounded-rans",
               "guaranteed max joint error (lever-arm steps, FK-verified), order-1/2 prediction, 16-way static rANS",
               ".bra", bounded::kMagic, [](const CodecOptions& opt) -> std::unique_ptr<Codec> {
                 return std::make_unique<BoundedCodec>(parse_options(opt));
               }};
  e.options = {{"max-error", "CM", "0.5", "guaranteed bound on every joint's distance to the original, in cm"},
               {"nd", "INT", "512", "frames per segment (each has its own models: random access unit)"},
               {"predictor", "auto|1|2", "auto", "per column and segment: previous value (1) or linear extrapolation (2)"},
               {"verify", "0|1", "1", "1: scale steps until the measured FK error meets the bound; 0: analytic bound only"},
               {"decoder", "auto|scalar|avx2|avx512", "auto",
                "symbol decoder's instruction set (same output on every path; auto: the best this CPU has)"}};
  e.frontier_grid = [](bool reduced) {
    // 0.01..5 cm on a log grid (three points a decade; the reduced grid one).
    const std::vector<const char*> full = {"0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1", "2", "5"};
    const std::vector<const char*> few = {"0.01", "0.1", "1", "5"};
    std::vector<CodecOptions> g;
    for (const char* v : reduced ? few : full) g.push_back({{"max-error", v}});
    return g;
  };
  return e;
}

}  // namespace bap
