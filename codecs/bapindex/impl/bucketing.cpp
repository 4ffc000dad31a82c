#include "codecs/bapindex/impl/bucketing.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bap::bapindex::impl {

void sorted_entries(const std::int64_t* key, std::size_t row0, std::size_t rows, std::size_t m, std::vector<Entry>& out) {
  out.resize(rows * m);
  const std::int64_t* k = key + row0 * m;
  for (std::size_t p = 0; p < rows * m; ++p)
    out[p] = Entry{k[p], static_cast<std::uint32_t>(p), static_cast<std::uint32_t>(p % m)};
  std::sort(out.begin(), out.end(), [](const Entry& a, const Entry& b) {
    return a.key < b.key || (a.key == b.key && a.pos < b.pos);
  });
}

void distinct_keys_by_fdf(std::span<const Entry> sorted, std::size_t m, std::vector<std::uint32_t>& out) {
  // A key is present for FDF = f when its largest column is ≥ f.
  out.assign(m + 1, 0);
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t end = i;
    std::uint32_t max_col = 0;
    for (; end < sorted.size() && sorted[end].key == sorted[i].key; ++end) max_col = std::max(max_col, sorted[end].col);
    ++out[max_col];
    i = end;
  }
  std::uint32_t acc = 0;
  for (std::size_t f = m + 1; f-- > 0;) {
    const std::uint32_t here = f < m ? out[f] : 0;
    acc += here;
    out[f] = acc;
  }
}

namespace {

// Accumulates one bucket's table entry for each mode (sec. 3.2).
template <TableMode Mode>
struct Accumulator {
  double sum = 0, norm = 0;
  int min_level = std::numeric_limits<int>::max();
  void add(double v, int level, double w) {
    if constexpr (Mode == TableMode::mean) {
      sum += v;
      norm += 1;
    } else if constexpr (Mode == TableMode::weighted) {  // eq. 1
      sum += w * v;
      norm += w;
    } else {  // selective: only the values at the smallest level present count
      if (level < min_level) {
        min_level = level;
        sum = 0;
        norm = 0;
      }
      if (level == min_level) {
        sum += v;
        norm += 1;
      }
    }
  }
  float value() const { return static_cast<float>(sum / norm); }
};

template <TableMode Mode>
int build(const SegmentInput& in, float* table, std::uint16_t* idx, std::uint32_t* bucket_count) {
  const std::span<const Entry> e = in.sorted;
  const std::uint32_t fdf = static_cast<std::uint32_t>(in.fdf);
  const int K = 1 << in.bits;
  // Pass 1: values and distinct keys that take part.
  std::size_t total = in.values, groups = in.groups;
  if (!in.counts_known) {
    total = 0;
    groups = 0;
    bool first = true;
    std::int64_t prev = 0;
    for (const Entry& x : e) {
      if (x.col < fdf) continue;
      ++total;
      if (first || x.key != prev) ++groups;
      first = false;
      prev = x.key;
    }
  }
  if (bucket_count) std::fill(bucket_count, bucket_count + K, 0u);
  if (total == 0) {
    std::fill(table, table + K, 0.0f);
    return 0;
  }
  std::size_t left_values = total, left_groups = groups;
  int j = 0, left_buckets = K;
  double target = static_cast<double>(left_values) / left_buckets;
  std::size_t cur = 0;
  Accumulator<Mode> acc;
  std::size_t i = 0;
  const std::size_t size = e.size();
  while (i < size) {
    if (e[i].col < fdf) {
      ++i;
      continue;
    }
    const std::int64_t k = e[i].key;
    std::size_t end = i, c = 0;
    for (; end < size && e[end].key == k; ++end) c += e[end].col >= fdf;
    if (cur > 0 && left_buckets > 1 &&
        (static_cast<double>(cur) + 0.5 * static_cast<double>(c) > target ||
         left_groups <= static_cast<std::size_t>(left_buckets - 1))) {
      table[j] = acc.value();
      if (bucket_count) bucket_count[j] = static_cast<std::uint32_t>(cur);
      left_values -= cur;
      --left_buckets;
      ++j;
      cur = 0;
      acc = Accumulator<Mode>{};
      target = static_cast<double>(left_values) / left_buckets;
    }
    const std::uint16_t bucket = static_cast<std::uint16_t>(j);
    for (std::size_t q = i; q < end; ++q) {
      const Entry& x = e[q];
      if (x.col < fdf) continue;
      idx[x.pos] = bucket;
      acc.add(in.d[x.pos], in.level[x.col], in.weight[x.col]);
    }
    cur += c;
    --left_groups;
    i = end;
  }
  table[j] = acc.value();
  if (bucket_count) bucket_count[j] = static_cast<std::uint32_t>(cur);
  const int used = j + 1;
  std::fill(table + used, table + K, table[used - 1]);
  return used;
}

}  // namespace

int build_table(const SegmentInput& in, float* table, std::uint16_t* idx, std::uint32_t* bucket_count) {
  switch (in.lut) {
    case TableMode::mean: return build<TableMode::mean>(in, table, idx, bucket_count);
    case TableMode::weighted: return build<TableMode::weighted>(in, table, idx, bucket_count);
    case TableMode::selective: break;
  }
  return build<TableMode::selective>(in, table, idx, bucket_count);
}

std::uint16_t nearest_index(const float* table, int bits, double r) {
  const int K = 1 << bits;
  const float* it = std::lower_bound(table, table + K, r, [](float t, double v) { return t < v; });
  std::ptrdiff_t k = it - table;
  if (k == K) return static_cast<std::uint16_t>(K - 1);
  if (k > 0 && std::abs(r - table[k - 1]) <= std::abs(table[k] - r)) {
    // the first of equal entries below
    const float v = table[k - 1];
    while (k > 0 && table[k - 1] == v) --k;
    return static_cast<std::uint16_t>(k);
  }
  return static_cast<std::uint16_t>(k);
}

}  // namespace bap::bapindex::impl
