// Registers "bounded-rans": a guaranteed max joint error, decoded by a table walk. The guarantee's
// options, report lines and sweep are shared with bounded-pack (codecs/bounded/bounded.h).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "base/arch.h"
#include "base/error.h"
#include "codecs/bounded/bounded.h"
#include "codecs/codec.h"
#include "codecs/study/equal_size.h"

namespace bap {

bounded::Predictor bounded::parse_predictor(const std::string& value) {
  if (value == "1") return Predictor::order1;
  if (value == "2") return Predictor::order2;
  return Predictor::automatic;  // the option's choices allow nothing else
}

const char* bounded::predictor_name(Predictor p) {
  return p == Predictor::automatic ? "auto" : p == Predictor::order1 ? "1" : "2";
}

bounded::DecodePath bounded::parse_decode_path(const std::string& value) {
  if (value == "scalar") return DecodePath::scalar;
  if (value == "avx2") return DecodePath::avx2;
  if (value == "avx512") return DecodePath::avx512;
  if (value == "neon") return DecodePath::neon;
  return DecodePath::automatic;
}

std::vector<std::string> bounded::decode_path_names() { return decoder_loops_of_this_build(); }

DecoderChoice bounded::decoder_choice(const std::string& codec, bool (*supported)(DecodePath), DecodePath (*best)()) {
  DecoderChoice c;
  c.paths = decode_path_names();
  c.resolve = [codec, supported, best, paths = c.paths](const std::string& requested) -> std::string {
    if (requested != "auto" && std::find(paths.begin(), paths.end(), requested) == paths.end())
      throw UsageError(fmt::format("{}: unknown decoder '{}' (auto, {})", codec, requested, fmt::join(paths, ", ")));
    const DecodePath p = parse_decode_path(requested);
    if (!supported(p))
      throw UsageError(fmt::format("{}: decoder {} needs an instruction set this CPU lacks (available: {})", codec,
                                   requested, decode_path_name(best())));
    return decode_path_name(p == DecodePath::automatic ? best() : p);
  };
  return c;
}

OptionSpec bounded::decoder_option(const std::string& help) {
  std::vector<std::string> choices = {"auto"};
  for (const auto& p : decode_path_names()) choices.push_back(p);
  OptionSpec decoder = choice_option("decoder", choices, "auto", help);
  decoder.decode = true;
  return decoder;
}

std::vector<OptionSpec> bounded::guarantee_options() {
  return {number_option("max-error", "CM", "0.5", 1e-4, 1000,
                        "guaranteed bound on every joint's distance to the original, in cm"),
          choice_option("predictor", {"auto", "1", "2"}, "auto",
                        "per column: previous value (1), linear extrapolation (2), or the cheaper (auto)"),
          flag_option("verify-bound", true,
                      "1: scale steps until the measured FK error meets the bound; 0: analytic bound only")};
}

std::vector<std::string> bounded::guarantee_lines(double target_cm, double measured_cm, double bound_cm,
                                                  double final_scale, double bound_scale, int fk_evaluations) {
  return {fmt::format("bound  target {:g} cm; measured max {:.4f} cm; analytic bound at the written steps {:.4f} cm",
                      target_cm, measured_cm, bound_cm),
          fmt::format("scale  verified step scale {:.4g} = {:.2f}× the bound-only scale ({} FK evaluations)",
                      final_scale, final_scale / bound_scale, fk_evaluations)};
}

SweepDimension bounded::max_error_sweep() {
  // 0.01..5 cm on a log grid (three points a decade; the reduced grid one).
  return {"max-error", {"0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1", "2", "5"}, {"0.01", "0.1", "1", "5"}};
}

namespace {

bounded::Params params_from(const OptionValues& o) {
  bounded::Params p;
  bounded::guarantee_from(o, "bounded-rans", bounded::decode_path_supported, p);
  p.nd = o.integer("nd");
  return p;
}

class BoundedCodec final : public Codec {
 public:
  explicit BoundedCodec(bounded::Params p) : p_(p) {}
  std::string name() const override { return "bounded-rans"; }
  std::string describe() const override {
    const char* pred = bounded::predictor_name(p_.predictor);
    return fmt::format("max-error={:g}cm nd={} predictor={} verify-bound={} coder=rans11x16{}", p_.max_error_cm, p_.nd, pred,
                       p_.verify ? 1 : 0,
                       p_.decoder == bounded::DecodePath::automatic
                           ? ""
                           : fmt::format(" decoder={}", bounded::decode_path_name(p_.decoder)));
  }
  Encoded encode(const Motion& m) const override { return bounded::encode(m, p_); }
  std::vector<std::string> encode_report(const Motion& m) const override {
    bounded::EncodeReport r;
    const Encoded e = bounded::encode(m, p_, &r);
    std::vector<std::string> lines = bounded::guarantee_lines(p_.max_error_cm, r.measured_max_cm, r.bound_cm,
                                                              r.final_scale, r.bound_scale, r.search_steps);
    lines.insert(lines.end(), {fmt::format("model  {} of {} column-segments predict at order 2; {} escapes; {} bytes of models",
                        r.order2_columns, r.columns, r.escapes, e.size.tables),
            fmt::format("coder  {:.0f} bytes of residual code; their order-0 entropy with free tables {:.0f} bytes",
                        r.coded_bits / 8, r.order0_bits / 8)});
    return lines;
  }
  StreamInfo stream_info(std::span<const std::byte> bytes, const std::string& file) const override {
    return bounded::stream_info(bytes, file);
  }
  void decode(std::span<const std::byte> bytes, MotionMatrix& out, const std::string& file) const override {
    bounded::decode(bytes, out, file, p_.decoder);
  }
  std::size_t decode_working_bytes(std::span<const std::byte> bytes) const override {
    return bounded::decode_working_bytes(bytes, "<stream>");
  }
  std::unique_ptr<PoseSampler> sampler(std::span<const std::byte> bytes, const std::string& file) const override {
    return std::make_unique<bounded::SegmentSampler>(bytes, file, p_.decoder);
  }
  std::string sample_cost() const override {
    return "O(nd): the whole segment holding the pose (rANS decodes in order from the segment start)";
  }

 private:
  bounded::Params p_;
};

}  // namespace

CodecEntry bounded_rans_codec_entry() {
  std::vector<OptionSpec> options = bounded::guarantee_options();
  options.push_back(int_option("nd", "512", 2, 1 << 24, "frames per segment (each has its own models: random access unit)"));
  options.push_back(bounded::decoder_option(
      "symbol decoder's instruction set (same output on every path; auto: the best this CPU has)"));
  CodecEntry e{"bounded-rans",
               "guaranteed max joint error (lever-arm steps, FK-verified), order-1/2 prediction, 16-way static rANS",
               ".bra", bounded::kMagic, std::move(options), [](const OptionValues& o) -> std::unique_ptr<Codec> {
                 return std::make_unique<BoundedCodec>(params_from(o));
               }};
  e.frontier_sweep = {bounded::max_error_sweep()};
  e.decoder_choice = bounded::decoder_choice("bounded-rans", bounded::decode_path_supported, bounded::best_decode_path);
  e.study_rows = {equal_size_row(e.name, e.name, *e.option("max-error"))};
  e.seed_options = {{}, {{"max-error", "0.01"}}, {{"max-error", "5"}, {"nd", "2"}}, {{"predictor", "1"}, {"nd", "3"}},
                    {{"verify-bound", "0"}}};
  return e;
}

}  // namespace bap
