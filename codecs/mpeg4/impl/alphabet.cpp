#include "codecs/mpeg4/impl/alphabet.h"

#include <algorithm>
#include <cmath>

namespace bap::mpeg4::impl {
namespace {

double log2_factorial(double c) { return std::lgamma(c + 1) / std::log(2.0); }

// Code length of the column under an all-ones, +1 adaptive model over `alphabet` symbols (escape
// included): the sequential probability is Π c_s! · (A−1)! / (A+n−1)!, exact until the first
// halving at 16383. Escapes add their 32 raw bits.
double window_bits(double alphabet, double n, double inside_log2_fact, double escapes) {
  return log2_factorial(alphabet + n - 1) - log2_factorial(alphabet - 1) - inside_log2_fact -
         log2_factorial(escapes) + 32 * escapes;
}

}  // namespace

ColumnRange choose_range(std::vector<std::int32_t>& values) {
  const double n = static_cast<double>(values.size());
  std::erase_if(values, [](std::int32_t v) { return v > kMaxRangeMin || v < -kMaxRangeMin; });
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  std::vector<std::int32_t> distinct;
  std::vector<double> count;
  for (std::int32_t v : values) {
    if (distinct.empty() || distinct.back() != v) {
      distinct.push_back(v);
      count.push_back(0);
    }
    ++count.back();
  }
  const std::size_t d = distinct.size();
  std::vector<double> inside(d + 1, 0), fact(d + 1, 0);  // prefix sums of counts and log2 c!
  for (std::size_t i = 0; i < d; ++i) {
    inside[i + 1] = inside[i] + count[i];
    fact[i + 1] = fact[i] + log2_factorial(count[i]);
  }
  ColumnRange best;
  double best_bits = INFINITY;
  auto consider = [&](std::size_t i, std::size_t j) {
    const std::int64_t width = std::int64_t{distinct[j]} - distinct[i] + 1;
    if (width + 1 > kMaxAlphabet) return;
    const double bits = window_bits(static_cast<double>(width + 1), n, fact[j + 1] - fact[i], n - (inside[j + 1] - inside[i]));
    if (bits < best_bits) {
      best_bits = bits;
      best = {distinct[i], static_cast<int>(width)};
    }
  };
  // Outliers sit at the ends: every window whose ends lie among the first and last `reach` values.
  const std::size_t reach = std::min<std::size_t>(d, 32);
  for (std::size_t i = 0; i < reach; ++i)
    for (std::size_t j = std::max(i, d - reach); j < d; ++j) consider(i, j);
  // And the windows that hold the most values at each start, for very wide columns.
  for (std::size_t i = 0, j = 0; i < d; ++i) {
    j = std::max(j, i);
    while (j + 1 < d && std::int64_t{distinct[j + 1]} - distinct[i] + 2 <= kMaxAlphabet) ++j;
    consider(i, j);
  }
  return best;
}

}  // namespace bap::mpeg4::impl
