// Registers "bounded-pack": bounded-rans's guarantee, fixed-width residual
// blocks, SIMD unpack, O(1) poses.
#include <fmt/format.h>

#include "base/checksum.h"
#include "codecs/bounded_pack/bounded_pack.h"
#include "codecs/codec.h"
#include "codecs/study/equal_size.h"
#include "base/error.h"

namespace bap {
namespace {

constexpr const char *kName = "bounded-pack";

bounded_pack::Params params_from(const OptionValues &o) {
  bounded_pack::Params p;
  bounded::guarantee_from(o, kName, bounded_pack::decode_path_supported, p);
  p.block = o.integer("block");
  p.narrow = o.flag("narrow");
  return p;
}

class PackCodec final : public Codec {
  bounded_pack::Params p_;

public:
  explicit PackCodec(bounded_pack::Params p) : p_(p) {}
  // Single poses: the codec's reason to exist, beside a streaming decode at
  // memory speed.
  std::string sample_cost() const override {
    return "O(1): one block's rows up to the pose (at most block − 1 unpacks "
           "of a row)";
  }
  std::unique_ptr<PoseSampler> sampler(std::span<const std::byte> bytes,
                                       const std::string &file) const override {
    return bounded_pack::open_sampler(bytes, file, p_.decoder);
  }
  std::string name() const override { return kName; }
  std::string describe() const override {
    std::string d = fmt::format(
        "max-error={:g}cm block={} predictor={} verify-bound={} narrow={}", p_.max_error_cm,
        p_.block, bounded::predictor_name(p_.predictor), p_.verify ? 1 : 0, p_.narrow ? 1 : 0);
    if (p_.decoder != bounded_pack::DecodePath::automatic)
      d += fmt::format(" decoder={}", bounded::decode_path_name(p_.decoder));
    return d;
  }
  Encoded encode(const Motion &m) const override {
    return bounded_pack::encode(m, p_);
  }
  std::vector<std::string> encode_report(const Motion &m) const override {
    bounded_pack::EncodeReport r;
    const Encoded e = bounded_pack::encode(m, p_, &r);
    const double total = static_cast<double>(e.bytes.size());
    std::vector<std::string> lines =
        bounded::guarantee_lines(p_.max_error_cm, r.measured_max_cm, r.bound_cm,
                                 r.final_scale, r.bound_scale, r.search_steps);
    lines.push_back(
        fmt::format("blocks {} of {} columns predict at order 2; residual rows "
                    "{} B, first rows {} B, widths {} B",
                    r.order2_columns, r.columns, r.residual_bytes, r.base_bytes,
                    r.width_bytes));
    lines.push_back(fmt::format("narrowing kept {} of {} one-bit narrowings of a block column", r.narrowed,
                                r.narrow_tried));
    lines.push_back(fmt::format(
        "escape a patched escape for outliers would save {} B ({:.1f}% of the "
        "stream)",
        r.escape_saving_bytes,
        100.0 * static_cast<double>(r.escape_saving_bytes) / total));
    return lines;
  }
  StreamInfo stream_info(std::span<const std::byte> bytes,
                   const std::string &file) const override {
    return bounded_pack::stream_info(bytes, file);
  }
  void decode(std::span<const std::byte> bytes, MotionMatrix &out,
              const std::string &file) const override {
    bounded_pack::decode(bytes, out, file, p_.decoder);
  }
};

} // namespace

CodecEntry bounded_pack_codec_entry() {
  std::vector<OptionSpec> options = bounded::guarantee_options();
  options.push_back(int_option("block", "16", 2, 64, "K, frames per block: the sampling unit, one width per column each"));
  options.push_back(flag_option("narrow", true,
                                "per block, each column's residuals re-quantised one bit narrower where FK keeps every frame "
                                "within the bound (encoder only; the stream format is the same)"));
  options.push_back(bounded::decoder_option(
      "block decoder's instruction set (same output on every path; avx512 needs VBMI)"));
  CodecEntry e{kName,
               "guaranteed max joint error (bounded-rans's steps), fixed-width residual blocks, SIMD unpack, O(1) poses",
               ".bpk", bounded_pack::kMagic, std::move(options),
               [](const OptionValues &o) -> std::unique_ptr<Codec> { return std::make_unique<PackCodec>(params_from(o)); }};
  // bounded-rans's sweep and 10 cm, so that the equal-error table brackets 5 cm (a bound of 5 cm
  // measures just under it).
  e.frontier_sweep = {bounded::max_error_sweep()};
  e.frontier_sweep[0].full.push_back("10");
  e.decoder_choice = bounded::decoder_choice(kName, bounded_pack::decode_path_supported, bounded_pack::best_decode_path);
  e.study_rows = {equal_size_row(e.name, e.name, *e.option("max-error"))};
  e.trailer_checksum = [](std::span<const std::byte> body) { return checksum_xxh3_32(body); };  // every version
  e.seed_options = {{}, {{"max-error", "0.01"}}, {{"max-error", "5"}, {"block", "2"}}, {{"predictor", "1"}, {"block", "5"}},
                    {{"block", "64"}}};
  return e;
}

} // namespace bap
