#include "codecs/study/equal_size.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bap {
namespace {

double four_digits(double x) { return std::stod(fmt::format("{:.4g}", x)); }

std::string column_name(std::string option) {
  std::replace(option.begin(), option.end(), '-', '_');
  return option;
}

}  // namespace

EqualSizeBound equal_size_bound(const OptionSpec& bound, const std::function<std::size_t(const CodecOptions&)>& file_bytes,
                                std::size_t budget_bytes, double start_cm) {
  // A declaration's mistake, not the user's: the bisection needs a finite range above 0 (log steps).
  if (bound.kind != OptionKind::number || !(bound.min > 0) || !std::isfinite(bound.max))
    throw std::logic_error("equal_size_bound: option " + bound.name + " is not a number with a finite range above 0");
  const double min_cm = bound.min, max_cm = bound.max;
  int encodes = 0;
  struct Tried {
    double bound = 0;
    std::size_t bytes = 0;
  };
  auto encode_at = [&](double b) {
    ++encodes;
    return Tried{b, file_bytes({{bound.name, fmt::format("{}", b)}})};
  };
  auto fits = [&](const Tried& t) { return t.bytes <= budget_bytes; };  // Table 2's rule: the whole file fits
  Tried lo, hi;  // lo: a bound whose file does not fit (bound 0: none tried); hi: one whose file fits
  bool have_hi = false;
  Tried t = encode_at(four_digits(std::clamp(start_cm, min_cm, max_cm)));
  if (fits(t)) {
    hi = t, have_hi = true;
    while (hi.bound > min_cm) {
      const Tried down = encode_at(four_digits(std::max(min_cm, hi.bound / 2)));
      if (!fits(down)) {
        lo = down;
        break;
      }
      hi = down;
    }
  } else {
    lo = t;
    while (lo.bound < max_cm) {
      const Tried up = encode_at(four_digits(std::min(max_cm, lo.bound * 2)));
      if (fits(up)) {
        hi = up, have_hi = true;
        break;
      }
      lo = up;
    }
  }
  if (have_hi && lo.bound > 0) {
    while (hi.bound / lo.bound > 1.001) {
      const double mid = four_digits(std::sqrt(lo.bound * hi.bound));
      if (mid <= lo.bound || mid >= hi.bound) break;  // neighbours at 4 digits
      const Tried x = encode_at(mid);
      (fits(x) ? hi : lo) = x;
    }
  }
  EqualSizeBound out;
  out.feasible = have_hi;
  const Tried& chosen = have_hi ? hi : lo;  // infeasible: the loosest bound tried, the range's top
  out.bound_cm = chosen.bound;
  out.option = fmt::format("{}", chosen.bound);
  out.bytes = chosen.bytes;
  out.tighter_cm = have_hi ? lo.bound : 0;
  out.tighter_bytes = have_hi ? lo.bytes : 0;
  out.encodes = encodes;
  return out;
}

StudyRow equal_size_row(std::string label, std::string title, const OptionSpec& bound) {
  StudyRow row;
  row.label = std::move(label);
  row.title = std::move(title);
  row.fits_budget = true;
  const std::string col = column_name(bound.name);
  row.choose = [bound, col](const StudyContext& ctx, const std::any&) {
    const EqualSizeBound eq = equal_size_bound(
        bound, [&](const CodecOptions& o) { return ctx.file_bytes(ctx.motion, o); }, ctx.budget_bytes,
        ctx.budget_max_error_cm);
    StudyChoice c;
    c.options = {{bound.name, eq.option}};
    c.feasible = eq.feasible;
    c.settings = {{col + "_bound_cm", TableCell::real(eq.bound_cm, 9)},
                  {"tighter_bound_cm", eq.tighter_cm > 0 ? TableCell::real(eq.tighter_cm, 9) : TableCell::empty()},
                  {"tighter_bound_bytes", eq.tighter_cm > 0 ? TableCell::integer(static_cast<long long>(eq.tighter_bytes))
                                                            : TableCell::empty()},
                  {"bisection_encode_calls", TableCell::integer(eq.encodes)}};
    return c;
  };
  return row;
}

}  // namespace bap
