// SegmentLists::build_lanes: build()'s bucketing for kLanes FDFs in one pass, lane l of every
// register holding FDF fdf[l]'s state (bucket, values and buckets left, slack, sums). A value
// takes part in the lanes whose FDF is ≤ its column, so each lane sees exactly build()'s list at
// its FDF, in the same (key, pos) order, and does build_pass's integer tests and float additions
// in that order: the tables and indices are bit for bit build()'s. Per value this is some forty
// vector instructions for eight FDFs, where build() spends ~65 on one.
#include "codecs/common/intrinsics.h"  // first: its pragmas cover this file

#include <algorithm>

#include "codecs/bapindex/impl/decode_kernels.h"
#include "codecs/bapindex/impl/segment_lists.h"

namespace bap::bapindex::impl {

namespace {

#define BAP_LANES __attribute__((target("avx512f,avx512bw,avx512vl,avx512dq,popcnt")))

constexpr std::size_t L = SegmentLists::kLanes;
static_assert(L == 8, "one zmm of 64-bit lanes");

// Per group and lane, how many of the group's values that lane takes (build()'s group_size at the
// lane's FDF), written at the group's index; lane totals in `total`. The same pass drops the
// values of columns < drop_below from the list (they are in no lane) and returns its new size.
BAP_LANES std::size_t count_lanes(ActiveEntry* e, std::size_t size, __m256i fdf, std::uint32_t drop_below,
                                  std::uint32_t* count, std::uint32_t* total) {
  __m256i acc = _mm256_setzero_si256(), sum = _mm256_setzero_si256();
  const __m256i minus_one = _mm256_set1_epi32(-1);
  std::uint32_t prev = ~std::uint32_t{0};
  std::size_t kept = 0;
  for (std::size_t q = 0; q < size; ++q) {
    const ActiveEntry x = e[q];
    const __mmask8 take = _mm256_cmpge_epu32_mask(_mm256_set1_epi32(static_cast<int>(x.col)), fdf);
    const __mmask8 same = static_cast<__mmask8>(0 - static_cast<unsigned>(x.group == prev));
    prev = x.group;
    acc = _mm256_maskz_mov_epi32(same, acc);
    acc = _mm256_mask_sub_epi32(acc, take, acc, minus_one);
    sum = _mm256_mask_sub_epi32(sum, take, sum, minus_one);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(count + std::size_t{x.group} * L), acc);
    e[kept] = x;  // stable, in place (kept ≤ q)
    kept += x.col >= drop_below;
  }
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(total), sum);
  return kept;
}

// Lane masks as all-ones / zero vectors, not k registers: on Zen 5 a compare into k and its use
// as a mask take ~9 cycles, where the sign of a difference (vpsraq) and a ternary-logic select
// take ~2 each, and the step-to-step chain below is made of them.
[[gnu::always_inline]] BAP_LANES inline __m512i negative(__m512i x) { return _mm512_srai_epi64(x, 63); }
[[gnu::always_inline]] BAP_LANES inline __m512i select(__m512i mask, __m512i a, __m512i b) {
  return _mm512_ternarylogic_epi64(mask, a, b, 0xCA);  // mask ? a : b, bit by bit
}
[[gnu::always_inline]] BAP_LANES inline __m512d and_pd(__m512d x, __m512i mask) {
  return _mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(x), mask));
}
[[gnu::always_inline]] BAP_LANES inline __m512d andnot_pd(__m512i mask, __m512d x) {
  return _mm512_castsi512_pd(_mm512_andnot_si512(mask, _mm512_castpd_si512(x)));
}

template <TableMode Mode>
BAP_LANES void bucket_lanes(const ActiveEntry* e, std::size_t size, const std::uint32_t* count, __m512i fdf,
                            std::size_t lanes, const std::uint32_t* total, const std::int64_t* groups, int bits,
                            const double* weight, float* tables, std::uint16_t* idx, double* close_sum,
                            double* close_norm, std::uint64_t* close_slot) {
  const std::uint64_t K = std::uint64_t{1} << bits;
  const __m512i one = _mm512_set1_epi64(1), zero = _mm512_setzero_si512();
  const __m512i fdf_minus_one = _mm512_sub_epi64(fdf, one);
  const __m512i no_level = _mm512_set1_epi64(std::int64_t{1} << 62);  // above every level rank
  const __m128i one16 = _mm_set1_epi16(1);
  // build_pass's state, lane by lane. Its test "2·cur + c > ⌊2·values_left / buckets_left⌋" is
  // c·buckets_left > excess = 2·values_left − 2·cur·buckets_left (the same for integers), excess
  // kept by additions. What the test of step q needs from step q − 1 is prepared both ways, as
  // if q − 1 closed (…_if_closed) and as if not, so the close of q − 1 only selects between them:
  // select, sign, ternary logic from one close to the next (a product and k-mask compares on
  // that chain made a step ~30 cycles).
  const __m512i values = _mm512_cvtepu32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(total)));
  __m512i cur = zero, twice_left = _mm512_add_epi64(values, values);
  __m512i excess_if_closed = zero, excess_if_not = twice_left;
  __m512i buckets_before = _mm512_set1_epi64(static_cast<long long>(K));  // before the last step's close
  __m512i slack_before = _mm512_sub_epi64(_mm512_loadu_si512(groups), _mm512_set1_epi64(static_cast<long long>(K - 1)));
  __m512i closed = zero;  // the last step's closes
  __m512i seen = zero;    // cur > 0: a group has started in the lane
  __m512i bucket = zero, min_level = no_level;
  const __m512i slot = _mm512_mullo_epi64(_mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0), _mm512_set1_epi64(static_cast<long long>(K)));
  __m128i bucket16 = _mm_setzero_si128();
  __m512d sum = _mm512_setzero_pd(), norm = _mm512_setzero_pd();
  // mean and selective: the norm is a count of values, kept as an integer and logged in the
  // slot's high bits (one compress fewer per step); the same double once converted.
  constexpr bool counted = Mode != TableMode::weighted;
  constexpr int kSlotBits = 20;  // slot < kLanes · 2^16
  __m512i taken = zero;
  std::size_t closes = 0;
  std::uint32_t prev = ~std::uint32_t{0};
  for (std::size_t q = 0; q < size; ++q) {
    const ActiveEntry& x = e[q];
    const __m512i active = negative(_mm512_sub_epi64(fdf_minus_one, _mm512_set1_epi64(x.col)));  // col ≥ fdf
    const __mmask8 first = static_cast<__mmask8>(0 - static_cast<unsigned>(x.group != prev));
    prev = x.group;
    // c: the group's values in each lane at its first value (0 elsewhere: no group starts there).
    const __m512i c = _mm512_maskz_cvtepu32_epi64(
        first, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(count + std::size_t{x.group} * L)));
    const __m512i starts = negative(_mm512_sub_epi64(zero, c));
    const __m512i c_times_before = _mm512_mullo_epi64(c, buckets_before);
    // This step's state: the last step's close applied.
    const __m512i P = select(closed, _mm512_sub_epi64(c_times_before, c), c_times_before);  // c·buckets_left
    const __m512i excess = select(closed, excess_if_closed, excess_if_not);
    const __m512i buckets_left = _mm512_add_epi64(buckets_before, closed);
    const __m512i slack = _mm512_sub_epi64(slack_before, closed);
    // The test, from values ready before the last close: c·buckets_left > excess or slack ≤ 0.
    // build_pass's "buckets_left > 1" needs no test here: with one bucket left slack counts the
    // groups left (≥ 1) and excess = 2·values_left − 2·cur ≥ 2c > P = c, so neither holds.
    const __m512i over = negative(select(closed, _mm512_add_epi64(_mm512_sub_epi64(excess_if_closed, c_times_before), c),
                                         _mm512_sub_epi64(excess_if_not, c_times_before)));
    const __m512i spent = select(closed, negative(slack_before), negative(_mm512_sub_epi64(slack_before, one)));
    const __m512i may = _mm512_and_si512(starts, seen);
    const __m512i close = _mm512_ternarylogic_epi64(may, over, spent, 0xE0);  // may & (over | spent)
    const __mmask8 close_k = _mm512_movepi64_mask(close);
    // Closed buckets go to a log, replayed into the tables after the pass (no scatter here).
    _mm512_storeu_pd(close_sum + closes, _mm512_maskz_compress_pd(close_k, sum));
    if constexpr (counted) {
      const __m512i code = _mm512_or_si512(_mm512_slli_epi64(taken, kSlotBits), _mm512_add_epi64(slot, bucket));
      _mm512_storeu_si512(close_slot + closes, _mm512_maskz_compress_epi64(close_k, code));
    } else {
      _mm512_storeu_pd(close_norm + closes, _mm512_maskz_compress_pd(close_k, norm));
      _mm512_storeu_si512(close_slot + closes, _mm512_maskz_compress_epi64(close_k, _mm512_add_epi64(slot, bucket)));
    }
    closes += static_cast<std::size_t>(__builtin_popcount(close_k));
    // The next step's inputs, both ways.
    const __m512i twice_cur = _mm512_add_epi64(cur, cur), twice_P = _mm512_add_epi64(P, P);
    excess_if_closed = _mm512_add_epi64(_mm512_sub_epi64(twice_left, _mm512_add_epi64(twice_cur, twice_P)), _mm512_add_epi64(c, c));
    excess_if_not = _mm512_sub_epi64(excess, twice_P);
    twice_left = _mm512_sub_epi64(twice_left, _mm512_and_si512(twice_cur, close));
    cur = select(close, c, _mm512_add_epi64(cur, c));
    slack_before = _mm512_add_epi64(slack, starts);  // a started group is one fewer left
    seen = _mm512_or_si512(seen, starts);
    buckets_before = buckets_left;
    closed = close;
    bucket = _mm512_sub_epi64(bucket, close);
    bucket16 = _mm_mask_add_epi16(bucket16, close_k, bucket16, one16);
    // Lanes that do not take this value never read its slot.
    _mm_storeu_si128(reinterpret_cast<__m128i*>(idx + std::size_t{x.pos} * L), bucket16);
    // The sums: a closed bucket restarts at +0.0; a lane not taking the value adds +0.0, which
    // changes nothing (a sum from +0.0 is never −0.0).
    if constexpr (Mode == TableMode::mean) {
      sum = _mm512_add_pd(andnot_pd(close, sum), and_pd(_mm512_set1_pd(x.d), active));
      taken = _mm512_add_epi64(_mm512_andnot_si512(close, taken), _mm512_and_si512(one, active));
    } else if constexpr (Mode == TableMode::weighted) {  // eq. 1
      const double w = weight[x.col];
      sum = _mm512_add_pd(andnot_pd(close, sum), and_pd(_mm512_set1_pd(w * x.d), active));
      norm = _mm512_add_pd(andnot_pd(close, norm), and_pd(_mm512_set1_pd(w), active));
    } else {  // selective, as Accumulator::add: a smaller level restarts the sums
      const __m512i level = select(active, _mm512_set1_epi64(x.level), no_level);
      const __m512i reset = select(close, no_level, min_level);
      const __m512i restart = negative(_mm512_sub_epi64(level, reset));  // level < min_level
      min_level = _mm512_min_epi64(reset, level);
      const __m512i take = _mm512_andnot_si512(negative(_mm512_sub_epi64(min_level, level)), active);  // level = min
      const __m512i drop = _mm512_or_si512(close, restart);
      sum = _mm512_add_pd(andnot_pd(drop, sum), and_pd(_mm512_set1_pd(x.d), take));
      taken = _mm512_add_epi64(_mm512_andnot_si512(drop, taken), _mm512_and_si512(one, take));
    }
  }
  if constexpr (counted) {
    constexpr std::uint64_t kSlotMask = (std::uint64_t{1} << kSlotBits) - 1;
    for (std::size_t i = 0; i < closes; ++i)
      tables[close_slot[i] & kSlotMask] =
          static_cast<float>(close_sum[i] / static_cast<double>(close_slot[i] >> kSlotBits));
    norm = _mm512_cvtepu64_pd(taken);
  } else {
    for (std::size_t i = 0; i < closes; ++i) tables[close_slot[i]] = static_cast<float>(close_sum[i] / close_norm[i]);
  }
  alignas(64) double sums[L], norms[L];
  alignas(64) std::uint64_t last[L];
  _mm512_store_pd(sums, sum);
  _mm512_store_pd(norms, norm);
  _mm512_store_si512(last, bucket);
  for (std::size_t l = 0; l < lanes; ++l) {
    float* table = tables + l * K;
    if (total[l] == 0) {  // no values (FDF = m): build()'s zero table
      std::fill(table, table + K, 0.0f);
      continue;
    }
    table[last[l]] = static_cast<float>(sums[l] / norms[l]);
    std::fill(table + last[l] + 1, table + K, table[last[l]]);
  }
}

}  // namespace

bool SegmentLists::lanes_supported() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq") &&
                          __builtin_cpu_supports("popcnt") && cpu_has_avx2();
  return yes;
}

BAP_LANES void SegmentLists::build_lanes(std::size_t k, const std::size_t* fdf, std::size_t lanes, const Table& t,
                                         float* tables, std::uint16_t* idx) {
  ActiveEntry* e = entries_.data() + k * nd_ * m_;
  const std::size_t K = std::size_t{1} << t.bits;
  // Lanes past `lanes` get an FDF no column reaches: they take no value.
  alignas(32) std::uint32_t fdf32[L];
  alignas(64) std::uint64_t fdf64[L];
  alignas(64) std::int64_t groups[L];
  for (std::size_t l = 0; l < L; ++l) {
    const bool used = l < lanes;
    fdf32[l] = used ? static_cast<std::uint32_t>(fdf[l]) : ~std::uint32_t{0};
    fdf64[l] = fdf32[l];
    groups[l] = used ? static_cast<std::int64_t>(groups_[k * (m_ + 1) + fdf[l]]) : 0;
  }
  lane_count_.resize(std::max(lane_count_.size(), size_[k] * L));
  close_sum_.resize(L * K + L);
  close_norm_.resize(L * K + L);
  close_slot_.resize(L * K + L);
  alignas(32) std::uint32_t total[L];
  // Drops the columns < fdf[0] as drop_columns_below() would, but leaves group_size_ as it was:
  // only build_lanes() may follow, until the next split().
  group_sizes_stale_ = true;
  const std::size_t size = size_[k] =
      count_lanes(e, size_[k], _mm256_load_si256(reinterpret_cast<const __m256i*>(fdf32)),
                  static_cast<std::uint32_t>(std::max(fdf[0], fdf_)), lane_count_.data(), total);
  const __m512i f = _mm512_load_si512(fdf64);
  switch (t.lut) {
    case TableMode::mean:
      bucket_lanes<TableMode::mean>(e, size, lane_count_.data(), f, lanes, total, groups, t.bits, t.weight, tables, idx,
                                    close_sum_.data(), close_norm_.data(), close_slot_.data());
      break;
    case TableMode::weighted:
      bucket_lanes<TableMode::weighted>(e, size, lane_count_.data(), f, lanes, total, groups, t.bits, t.weight, tables,
                                        idx, close_sum_.data(), close_norm_.data(), close_slot_.data());
      break;
    case TableMode::selective:
      bucket_lanes<TableMode::selective>(e, size, lane_count_.data(), f, lanes, total, groups, t.bits, t.weight, tables,
                                         idx, close_sum_.data(), close_norm_.data(), close_slot_.data());
      break;
  }
}

}  // namespace bap::bapindex::impl
