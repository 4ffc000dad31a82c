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

void SegmentLists::split(std::span<const Entry> all, const std::uint32_t* row_of, const double* d, const int* level,
                         std::size_t rows, std::size_t m, std::size_t nd) {
  m_ = m;
  nd_ = nd;
  fdf_ = 0;
  const std::size_t segs = (rows + nd - 1) / nd;
  entries_.resize(rows * m);
  size_.assign(segs, 0);
  groups_.assign(segs * (m + 1), 0);
  segment_of_row_.resize(rows);
  for (std::size_t r = 0; r < rows; ++r) segment_of_row_[r] = static_cast<std::uint32_t>(r / nd);
  next_group_.assign(segs, 0);
  group_max_col_.assign(segs, 0);
  last_key_.assign(segs, 0);
  // A segment's subsequence of the clip's (key, pos) order is its own (key, pos) order.
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Entry& e = all[i];
    const std::size_t k = segment_of_row_[row_of[i]];
    if (next_group_[k] == 0 || e.key != last_key_[k]) {  // a new distinct key: close the last one
      if (next_group_[k] > 0) ++groups_[k * (m + 1) + group_max_col_[k]];
      last_key_[k] = e.key;
      ++next_group_[k];
      group_max_col_[k] = 0;
    }
    group_max_col_[k] = std::max(group_max_col_[k], e.col);
    const std::size_t first = k * nd * m;
    entries_[first + size_[k]++] = ActiveEntry{d[e.pos], static_cast<std::uint32_t>(e.pos - first), next_group_[k] - 1,
                                               e.col, level[e.col]};
  }
  // A key is present for FDF = f when its largest column is ≥ f: suffix sums.
  for (std::size_t k = 0; k < segs; ++k) {
    if (next_group_[k] > 0) ++groups_[k * (m + 1) + group_max_col_[k]];
    std::uint32_t* g = groups_.data() + k * (m + 1);
    std::uint32_t acc = 0;
    for (std::size_t f = m; f-- > 0;) g[f] = acc += g[f];
    g[m] = 0;
  }
}

void SegmentLists::drop_columns_below(std::size_t fdf) {
  if (fdf <= fdf_) return;
  fdf_ = fdf;
  const std::uint32_t f = static_cast<std::uint32_t>(fdf);
  for (std::size_t k = 0; k < size_.size(); ++k) {
    ActiveEntry* e = entries_.data() + k * nd_ * m_;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < size_[k]; ++i) {  // stable, without a branch per value
      e[kept] = e[i];
      kept += e[i].col >= f;
    }
    size_[k] = kept;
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
      // Adding +0.0 leaves the sum (never −0.0) as it is: the same sums as a branch, without one.
      const bool take = level == min_level;
      sum += take ? v : 0.0;
      norm += take ? 1.0 : 0.0;
    }
  }
  float value() const { return static_cast<float>(sum / norm); }
};

// The two inputs build() reads, in (key, pos) order: the encoder's entries, of which only columns
// ≥ FDF are indexed, and the search's compacted ones, all indexed.
struct SortedEntries {
  const SegmentInput& in;
  std::size_t size() const { return in.sorted.size(); }
  bool indexed(std::size_t i) const { return in.sorted[i].col >= in.fdf; }
  std::int64_t key(std::size_t i) const { return in.sorted[i].key; }
  std::uint32_t pos(std::size_t i) const { return in.sorted[i].pos; }
  double d(std::size_t i) const { return in.d[in.sorted[i].pos]; }
  int level(std::size_t i) const { return in.level[in.sorted[i].col]; }
  double weight(std::size_t i) const { return in.weight[in.sorted[i].col]; }
};
struct CompactedEntries {
  const ActiveEntry* e;
  std::size_t n;
  const double* w;
  std::size_t size() const { return n; }
  static bool indexed(std::size_t) { return true; }
  std::uint32_t key(std::size_t i) const { return e[i].group; }
  std::uint32_t pos(std::size_t i) const { return e[i].pos; }
  double d(std::size_t i) const { return e[i].d; }
  int level(std::size_t i) const { return e[i].level; }
  double weight(std::size_t i) const { return w[e[i].col]; }
};

// `total` values in `groups` distinct keys take part.
template <TableMode Mode, class Source>
int build(const Source& e, std::size_t total, std::size_t groups, int bits, float* table, std::uint16_t* idx,
          std::uint32_t* bucket_count) {
  const int K = 1 << bits;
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
    if (!e.indexed(i)) {
      ++i;
      continue;
    }
    const auto k = e.key(i);
    std::size_t end = i, c = 0;
    for (; end < size && e.key(end) == k; ++end) c += e.indexed(end);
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
      if (!e.indexed(q)) continue;
      idx[e.pos(q)] = bucket;
      acc.add(e.d(q), e.level(q), Mode == TableMode::weighted ? e.weight(q) : 0.0);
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

template <TableMode Mode>
int build(const SegmentInput& in, float* table, std::uint16_t* idx, std::uint32_t* bucket_count) {
  const SortedEntries e{in};
  // Pass 1: values and distinct keys that take part.
  std::size_t total = in.values, groups = in.groups;
  if (!in.counts_known) {
    total = 0;
    groups = 0;
    bool first = true;
    std::int64_t prev = 0;
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (!e.indexed(i)) continue;
      ++total;
      if (first || e.key(i) != prev) ++groups;
      first = false;
      prev = e.key(i);
    }
  }
  return build<Mode>(e, total, groups, in.bits, table, idx, bucket_count);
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

int build_table_active(const ActiveEntry* entries, std::size_t size, std::size_t groups, int bits, TableMode lut,
                       const double* weight, float* table, std::uint16_t* idx) {
  const CompactedEntries e{entries, size, weight};
  switch (lut) {
    case TableMode::mean: return build<TableMode::mean>(e, size, groups, bits, table, idx, nullptr);
    case TableMode::weighted: return build<TableMode::weighted>(e, size, groups, bits, table, idx, nullptr);
    case TableMode::selective: break;
  }
  return build<TableMode::selective>(e, size, groups, bits, table, idx, nullptr);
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
