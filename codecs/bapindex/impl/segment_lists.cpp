#include "codecs/bapindex/impl/segment_lists.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "base/arch.h"

namespace bap::bapindex::impl {

void SegmentLists::split(std::span<const Entry> all, const std::uint32_t* row_of, const double* d,
                         const std::uint32_t* level_rank, std::size_t rows, std::size_t m, std::size_t nd) {
  m_ = m;
  nd_ = nd;
  fdf_ = 0;
  group_sizes_stale_ = false;
  const std::size_t segs = (rows + nd - 1) / nd;
  entries_.resize(rows * m);
  size_.assign(segs, 0);
  groups_.assign(segs * (m + 1), 0);
  group_size_.assign(rows * m, 0);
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
    ++group_size_[first + next_group_[k] - 1];
    entries_[first + size_[k]++] = ActiveEntry{d[e.pos], static_cast<std::uint32_t>(e.pos - first),
                                               next_group_[k] - 1, e.col, level_rank[e.col]};
  }
  // A key is present for FDF = f when its largest column is ≥ f: suffix sums (distinct_keys_by_fdf).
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
  if (group_sizes_stale_) throw std::logic_error("SegmentLists: drop_columns_below after build_lanes");
  const std::uint32_t f = static_cast<std::uint32_t>(fdf);
  for (std::size_t k = 0; k < size_.size(); ++k) {
    ActiveEntry* e = entries_.data() + k * nd_ * m_;
    std::uint32_t* group_size = group_size_.data() + k * nd_ * m_;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < size_[k]; ++i) {  // stable, without a branch per value
      const bool keep = e[i].col >= f;
      group_size[e[i].group] -= !keep;
      e[kept] = e[i];
      kept += keep;
    }
    size_[k] = kept;
  }
  fdf_ = fdf;
}

namespace {

// build_table's rules with the same arithmetic, without a branch per value or per group (only
// per closed bucket):
//  - a group's size comes from group_size at its first value;
//  - "cur + c/2 > target" is tested in integers, (2·cur + c)·buckets_left > 2·values_left: the
//    same test, since unequal sides differ by ≥ 1/(2·buckets_left), far above target's rounding
//    (values_left < 2^52);
//  - a bucket's sum and norm are the two lanes of one vector register: selective mode restarts
//    them by bit masks, not a branch (a new minimum level comes at random within a bucket);
//    +0.0, never −0.0, adds nothing to a sum that starts at +0.0.
using Pair = double __attribute__((vector_size(16)));
using PairBits = std::uint64_t __attribute__((vector_size(16)));

template <TableMode Mode>
int build_pass(ActiveEntry* e, std::size_t& size, std::size_t groups, std::uint32_t* group_size,
               std::uint32_t next_fdf, const SegmentLists::Table& t, float* table, std::uint16_t* idx) {
  const int K = 1 << t.bits;
  if (size == 0) {
    std::fill(table, table + K, 0.0f);
    return 0;
  }
  Pair sum_norm = {0.0, 0.0};
  std::uint32_t min_level = ~std::uint32_t{0};  // selective
  // Bucket j may close while buckets remain after it: (2·cur + c)·buckets_left > 2·values_left,
  // i.e. 2·cur + c > threshold = ⌊2·values_left / buckets_left⌋, or slack = groups_left −
  // (buckets_left − 1) ≤ 0. With one bucket left neither can hold.
  constexpr std::uint64_t kNever = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t left_values = size, left_buckets = static_cast<std::uint64_t>(K), cur = 0;
  std::uint64_t threshold = left_buckets > 1 ? 2 * left_values / left_buckets : kNever;
  std::int64_t slack = left_buckets > 1 ? static_cast<std::int64_t>(groups) - static_cast<std::int64_t>(left_buckets - 1)
                                        : std::numeric_limits<std::int64_t>::max();
  std::uint32_t j = 0;
  std::uint32_t prev = e[0].group + 1;
  std::size_t kept = 0;
  for (std::size_t q = 0; q < size; ++q) {
    const ActiveEntry x = e[q];
    const bool first = x.group != prev;  // the first value of its key
    prev = x.group;
    const std::uint64_t c = group_size[x.group] & (std::uint64_t{0} - first);
    if (first & (cur > 0) & ((2 * cur + c > threshold) | (slack <= 0))) [[unlikely]] {
      table[j] = static_cast<float>(sum_norm[0] / sum_norm[1]);
      left_values -= cur;
      --left_buckets;
      ++j;
      cur = 0;
      sum_norm = Pair{0.0, 0.0};
      min_level = ~std::uint32_t{0};
      threshold = left_buckets > 1 ? 2 * left_values / left_buckets : kNever;
      slack = left_buckets > 1 ? slack + 1 : std::numeric_limits<std::int64_t>::max();
    }
    cur += c;
    slack -= first;
    idx[x.pos] = static_cast<std::uint16_t>(j);
    if constexpr (Mode == TableMode::mean) {
      sum_norm += Pair{x.d, 1.0};
    } else if constexpr (Mode == TableMode::weighted) {  // eq. 1
      const double w = t.weight[x.col];
      sum_norm += Pair{w * x.d, w};
    } else {  // selective, as Accumulator::add: a smaller level restarts the sums
      const bool restart = x.level < min_level;
      min_level = std::min(min_level, x.level);
      const std::uint64_t carry = std::uint64_t{restart} - 1, take = std::uint64_t{0} - (x.level == min_level);
      sum_norm = (Pair)((PairBits)sum_norm & (PairBits{} + carry)) + (Pair)((PairBits)Pair{x.d, 1.0} & (PairBits{} + take));
    }
    // The next FDF's list, in place (kept ≤ q).
    const bool keep = x.col >= next_fdf;
    group_size[x.group] -= !keep;
    e[kept] = x;
    kept += keep;
  }
  size = kept;
  table[j] = static_cast<float>(sum_norm[0] / sum_norm[1]);
  const int used = static_cast<int>(j) + 1;
  std::fill(table + used, table + K, table[used - 1]);
  return used;
}

}  // namespace

int SegmentLists::build(std::size_t k, std::size_t next_fdf, const Table& t, float* table, std::uint16_t* idx) {
  if (group_sizes_stale_) throw std::logic_error("SegmentLists: build after build_lanes");
  ActiveEntry* e = entries_.data() + k * nd_ * m_;
  std::uint32_t* group_size = group_size_.data() + k * nd_ * m_;
  const std::size_t groups = groups_[k * (m_ + 1) + fdf_];
  const std::uint32_t drop = static_cast<std::uint32_t>(std::max(next_fdf, fdf_));
  switch (t.lut) {
    case TableMode::mean: return build_pass<TableMode::mean>(e, size_[k], groups, group_size, drop, t, table, idx);
    case TableMode::weighted:
      return build_pass<TableMode::weighted>(e, size_[k], groups, group_size, drop, t, table, idx);
    case TableMode::selective: break;
  }
  return build_pass<TableMode::selective>(e, size_[k], groups, group_size, drop, t, table, idx);
}

}  // namespace bap::bapindex::impl

#if !BAP_ARCH_X86_64
namespace bap::bapindex::impl {
// The lanes bucketing is AVX-512 (segment_lists_avx512.cpp); other builds bucket one FDF a pass.
bool SegmentLists::lanes_supported() { return false; }
void SegmentLists::build_lanes(std::size_t, const std::size_t*, std::size_t, const Table&, float*, std::uint16_t*) {
  throw std::logic_error("SegmentLists::build_lanes: an x86-64 AVX-512 build only (lanes_supported() is false)");
}
}  // namespace bap::bapindex::impl
#endif
