#pragma once
// Equal-frequency bucketing (sec. 3.1) and the per-segment lookup table (sec. 3.2, eq. 1), shared
// by the encoder and the QCP search so both produce the same table bit for bit.
#include <cstdint>
#include <span>
#include <vector>

#include "codecs/bapindex/bapindex.h"

namespace bap::bapindex::impl {

// One value of a segment of d. `pos` = row·m + column, rows counted from the segment's first row.
struct Entry {
  std::int64_t key;  // round(d · M)
  std::uint32_t pos;
  std::uint32_t col;
};

// Fills `out` with every value of d rows [row0, row0 + rows), all m columns, sorted by (key, pos).
void sorted_entries(const std::int64_t* key, std::size_t row0, std::size_t rows, std::size_t m, std::vector<Entry>& out);

struct SegmentInput {
  std::span<const Entry> sorted;  // from sorted_entries (columns < fdf are skipped)
  std::size_t fdf = 0;
  int bits = 8;
  TableMode lut = TableMode::selective;
  const double* d = nullptr;       // the segment's d, row-major with stride m (pos indexes it)
  const int* level = nullptr;      // per column
  const double* weight = nullptr;  // per column, eq. 1
  // Optional: the number of indexed values and of distinct keys among them (see distinct_keys_by_fdf);
  // when absent build_table counts them.
  bool counts_known = false;
  std::size_t values = 0, groups = 0;
};

// out[f] = number of distinct keys among the values of columns ≥ f, for f = 0..m.
void distinct_keys_by_fdf(std::span<const Entry> sorted, std::size_t m, std::vector<std::uint32_t>& out);

// Buckets the segment's indexed values into 2^b equal-frequency buckets and builds the 2^b table.
// Writes idx[pos] for every indexed value; bucket_count (if given, 2^b entries) gets each bucket's size.
// Returns the number of non-empty buckets. Rules (FORMAT.md, "Bucketing"):
//  - groups of equal keys are never split; they are taken in increasing key order;
//  - bucket j closes before the next group g (size c) when cur + c/2 > target_j, target_j being
//    (values not yet bucketed)/(buckets left) at the time j opened, or when the groups left can
//    no longer fill the buckets left; the last bucket takes whatever remains;
//  - with fewer distinct keys than 2^b each key has its own bucket; unused entries repeat the last
//    used one (the table stays non-decreasing).
int build_table(const SegmentInput& in, float* table, std::uint16_t* idx, std::uint32_t* bucket_count = nullptr);

// The table entry nearest to r (table non-decreasing, 2^b entries): closed-loop index choice.
std::uint16_t nearest_index(const float* table, int bits, double r);

}  // namespace bap::bapindex::impl
