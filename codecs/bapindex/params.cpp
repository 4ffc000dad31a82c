#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "codecs/bapindex/bapindex.h"
#include "base/error.h"

namespace bap::bapindex {

const char* table_mode_name(TableMode m) {
  switch (m) {
    case TableMode::mean: return "mean";
    case TableMode::weighted: return "weighted";
    case TableMode::selective: break;
  }
  return "selective";
}

TableMode parse_table_mode(const std::string& s) {
  if (s == "selective") return TableMode::selective;
  if (s == "mean") return TableMode::mean;
  if (s == "weighted") return TableMode::weighted;
  throw UsageError(fmt::format("bapindex: unknown lut '{}' (selective, mean or weighted)", s));
}

std::vector<std::uint16_t> column_order(const Motion& mo, FdfOrder o) {
  std::vector<std::uint16_t> order(mo.columns.size());
  for (std::size_t c = 0; c < order.size(); ++c) order[c] = static_cast<std::uint16_t>(c);
  if (o == FdfOrder::level)
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint16_t a, std::uint16_t b) { return mo.columns[a].level < mo.columns[b].level; });
  return order;
}

std::string Params::describe() const {
  std::string s = fmt::format("FDF={} b={} nd={} lut={}", fdf, bits, nd > 0 ? std::to_string(nd) : "n-1",
                              table_mode_name(lut));
  if (lut == TableMode::weighted) s += fmt::format(" alpha={:g}", alpha);
  if (rqt != 10000.0) s += fmt::format(" rqt={:g}", rqt);
  if (pack) s += " packed";
  if (closed_loop) s += " closed-loop";
  if (unwrap) s += " unwrap";
  if (fdf_order == FdfOrder::level) s += " fdf-order=level";
  if (decode.path != DecoderPath::automatic) s += fmt::format(" decoder={}", decoder_path_name(decode.path));
  if (!decode.verify) s += " verify=0";
  return s;
}

void validate(const Params& p, std::size_t m) {
  if (p.fdf < 0 || static_cast<std::size_t>(p.fdf) > m)
    throw UsageError(fmt::format("bapindex: impossible QCP: FDF={} outside 0..m={}", p.fdf, m));
  if (p.bits < kMinBits || p.bits > kMaxBits)
    throw UsageError(fmt::format("bapindex: impossible QCP: b={} outside {}..{}", p.bits, kMinBits, kMaxBits));
  if (p.nd < 0 || static_cast<std::size_t>(p.nd) >= kMaxFrames)
    throw UsageError(fmt::format("bapindex: impossible QCP: nd={} (nd ≥ 1, or absent for n−1)", p.nd));
  if (!(std::isfinite(p.rqt) && p.rqt > 0))
    throw UsageError(fmt::format("bapindex: rqt must be a positive number, got {}", p.rqt));
  if (!(std::isfinite(p.alpha) && p.alpha >= 0 && p.alpha <= kMaxAlpha))
    throw UsageError(fmt::format("bapindex: alpha must be in [0, {}], got {}", kMaxAlpha, p.alpha));
}

const std::vector<OptionSpec>& option_specs() {
  static const std::vector<OptionSpec> specs = [] {
    std::vector<std::string> decoders = {"auto"};
    for (const std::string& p : decoder_path_names()) decoders.push_back(p);
    OptionSpec decoder = choice_option("decoder", decoders, "auto",
                                       "decoder loop (all bit-identical); auto: the widest this CPU runs");
    decoder.decode = true;
    OptionSpec verify = flag_option("verify", true, "check the trailer checksum on decode (0: time the loop alone)");
    verify.decode = true;
    return std::vector<OptionSpec>{
        int_option("fdf", "0", 0, kMaxDofs, "leading columns kept as float32 (FDF), 0..m"),
        int_option("bits", "8", kMinBits, kMaxBits, "index bits b"),
        int_option("nd", "n-1", 1, static_cast<double>(kMaxFrames - 1), "rows of d per segment"),
        choice_option("lut", {"selective", "mean", "weighted"}, "selective", "table entry of a bucket (sec. 3.2, eq. 1)"),
        number_option("alpha", "FLOAT", "1", 0, kMaxAlpha, "eq. 1 weight exponent (lut weighted only)"),
        number_option("rqt", "FLOAT", "10000", 1e-6, 1e12,
                      "resolution term M: values scaled by M and rounded before bucketing"),
        flag_option("closed-loop", false, "index against the reconstructed previous row"),
        flag_option("unwrap", false, "unwrap Euler angles across ±180° before differencing"),
        flag_option("pack", false, "bit-packed b-bit indices"),
        choice_option("fdf-order", {"file", "level"}, "file",
                      "first FDF columns in ASF file order, or sorted by level (stored)"),
        decoder,
        verify,
    };
  }();
  return specs;
}

Params params_from(const OptionValues& o) {
  Params p;
  p.fdf = o.integer("fdf");
  p.bits = o.integer("bits");
  if (o.given("nd")) p.nd = o.integer("nd");
  p.lut = parse_table_mode(o.text("lut"));
  p.alpha = o.number("alpha");
  p.rqt = o.number("rqt");
  p.closed_loop = o.flag("closed-loop");
  p.unwrap = o.flag("unwrap");
  p.pack = o.flag("pack");
  p.fdf_order = o.text("fdf-order") == "level" ? FdfOrder::level : FdfOrder::file;
  p.decode.path = parse_decoder_path(o.text("decoder"));
  p.decode.verify = o.flag("verify");
  if (o.given("alpha") && p.lut != TableMode::weighted)
    throw UsageError("bapindex: --alpha applies only to --lut weighted");
  // The specs checked every range; FDF ≤ m is checked at encode time (validate()), when m is known.
  return p;
}

Params parse_options(const CodecOptions& opt) { return params_from(OptionValues("bapindex", option_specs(), opt)); }

Shape shape_of(const Params& p, std::size_t n, std::size_t m) {
  Shape s;
  s.n = n;
  s.m = m;
  s.fdf = static_cast<std::size_t>(p.fdf);
  s.bits = p.bits;
  s.nd = static_cast<std::size_t>(p.nd);
  s.packed = p.pack;
  s.ordered = p.fdf_order == FdfOrder::level;
  return s;
}

Shape Header::shape() const {
  Shape s;
  s.n = n;
  s.m = m;
  s.fdf = fdf;
  s.bits = bits;
  s.nd = nd;
  s.packed = pack;
  s.ordered = ordered;
  return s;
}

}  // namespace bap::bapindex
