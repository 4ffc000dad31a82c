#include "codecs/entropy/entropy_stats.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace bap {

double order0_bits(std::span<const std::int32_t> values) {
  if (values.empty()) return 0;
  std::vector<std::int32_t> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(sorted.size());
  double bits = 0;
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    const double count = static_cast<double>(j - i);
    bits += count * std::log2(n / count);
    i = j;
  }
  return bits;
}

}  // namespace bap
