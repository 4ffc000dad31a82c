#include "bench/runner/equal_size.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "codecs/bapindex/qcp_search.h"
#include "codecs/codec.h"

namespace bap::bench {
namespace {

double four_digits(double x) { return std::stod(fmt::format("{:.4g}", x)); }

}  // namespace

EqualSizeBound equal_size_bound(const std::string& codec, const Motion& m, std::size_t budget_bytes, double start_cm) {
  const CodecEntry& entry = find_codec(codec);
  const OptionSpec* spec = entry.option("max-error");
  // A caller's mistake, not the user's: the bisection needs a finite range above 0 (log steps).
  if (!spec || spec->kind != OptionKind::number || !(spec->min > 0) || !std::isfinite(spec->max))
    throw std::logic_error("equal_size_bound: codec " + codec + " has no bounded number option max-error");
  const double min_cm = spec->min, max_cm = spec->max;
  int encodes = 0;
  struct Tried {
    double bound = 0;
    std::size_t bytes = 0;
  };
  auto encode_at = [&](double bound) {
    ++encodes;
    return Tried{bound, entry.create({{"max-error", fmt::format("{}", bound)}})->encode(m).bytes.size()};
  };
  auto fits = [&](const Tried& t) { return bapindex::fits(t.bytes, budget_bytes); };  // Table 2's rule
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

}  // namespace bap::bench
