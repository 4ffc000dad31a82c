#include "bench/runner/equal_size.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "codecs/bapindex/qcp_search.h"
#include "codecs/codec.h"

namespace bap::bench {
namespace {

double four_digits(double x) { return std::stod(fmt::format("{:.4g}", x)); }

}  // namespace

EqualSizeBound equal_size_bound(const Motion& m, std::size_t budget_bytes, double start_cm) {
  EqualSizeBound best;
  EqualSizeBound largest;  // the loosest bound tried: what an infeasible row reports
  int encodes = 0;
  auto fits_at = [&](double bound) {
    const std::string text = fmt::format("{}", bound);
    const std::size_t bytes = find_codec("bounded-rans").create({{"max-error", text}})->encode(m).bytes.size();
    ++encodes;
    const bool fits = bapindex::fits(bytes, budget_bytes);  // Table 2's rule: the whole file fits
    if (fits && (!best.feasible || bytes > best.bytes || (bytes == best.bytes && bound < best.bound_cm)))
      best = {true, bound, text, bytes, 0};
    if (bound > largest.bound_cm) largest = {false, bound, text, bytes, 0};
    return fits;
  };
  double lo = 0, hi = 0;  // lo: does not fit (0: none found yet); hi: fits
  double e = four_digits(std::clamp(start_cm, kMinBoundCm, kMaxBoundCm));
  if (fits_at(e)) {
    hi = e;
    while (hi > kMinBoundCm) {
      const double down = four_digits(std::max(kMinBoundCm, hi / 2));
      if (!fits_at(down)) {
        lo = down;
        break;
      }
      hi = down;
    }
  } else {
    lo = e;
    while (lo < kMaxBoundCm) {
      const double up = four_digits(std::min(kMaxBoundCm, lo * 2));
      if (fits_at(up)) {
        hi = up;
        break;
      }
      lo = up;
    }
  }
  if (lo > 0 && hi > 0) {
    while (hi / lo > 1.001) {
      const double mid = four_digits(std::sqrt(lo * hi));
      if (mid <= lo || mid >= hi) break;  // neighbours at 4 digits
      (fits_at(mid) ? hi : lo) = mid;
    }
  }
  EqualSizeBound out = best.feasible ? best : largest;
  out.encodes = encodes;
  return out;
}

}  // namespace bap::bench
