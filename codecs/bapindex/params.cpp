#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "codecs/bapindex/bapindex.h"
#include "codecs/common/error.h"
#include "codecs/common/option_value.h"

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

FdfOrder parse_fdf_order(const std::string& s) {
  if (s == "file") return FdfOrder::file;
  if (s == "level") return FdfOrder::level;
  throw UsageError(fmt::format("bapindex: unknown fdf-order '{}' (file or level)", s));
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

Params parse_options(const CodecOptions& opt) {
  Params p;
  bool alpha_given = false;
  for (const auto& [k, v] : opt) {
    if (k == "fdf") p.fdf = static_cast<int>(parse_int_option("bapindex", k, v));
    else if (k == "bits") p.bits = static_cast<int>(parse_int_option("bapindex", k, v));
    else if (k == "nd") {
      p.nd = static_cast<int>(parse_int_option("bapindex", k, v));
      if (p.nd < 1) throw UsageError(fmt::format("bapindex: impossible QCP: nd={} (nd must be ≥ 1)", v));
    } else if (k == "lut") p.lut = parse_table_mode(v);
    else if (k == "alpha") p.alpha = parse_double_option("bapindex", k, v), alpha_given = true;
    else if (k == "rqt") p.rqt = parse_double_option("bapindex", k, v);
    else if (k == "closed-loop") p.closed_loop = parse_flag_option("bapindex", k, v);
    else if (k == "unwrap") p.unwrap = parse_flag_option("bapindex", k, v);
    else if (k == "pack") p.pack = parse_flag_option("bapindex", k, v);
    else if (k == "fdf-order") p.fdf_order = parse_fdf_order(v);
    else if (k == "decoder") p.decode.path = parse_decoder_path(v);
    else if (k == "verify") p.decode.verify = parse_flag_option("bapindex", k, v);
    else
      throw UsageError(fmt::format("bapindex: unknown option '{}' (known: fdf, bits, nd, lut, alpha, rqt, closed-loop, "
                                   "unwrap, pack, fdf-order, decoder, verify)",
                                   k));
  }
  if (alpha_given && p.lut != TableMode::weighted)
    throw UsageError("bapindex: --alpha applies only to --lut weighted");
  // FDF ≤ m is checked at encode time, when m is known.
  validate(p, static_cast<std::size_t>(p.fdf < 0 ? 0 : p.fdf));
  return p;
}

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
