#pragma once
// The QCP search's bucketing (sec. 3.1–3.2): for one nd, every segment's values in the (key, pos)
// order of sorted_entries, split from one sort of the whole clip, with the columns below the
// current FDF removed as FDF grows. build() gives the same table and indices as build_table()
// (bucketing.h), in one pass per FDF that also drops the next FDF's column.
#include <cstdint>
#include <span>
#include <vector>

#include "codecs/bapindex/impl/bucketing.h"

namespace bap::bapindex::impl {

struct ActiveEntry {
  double d;             // the value of d at pos
  std::uint32_t pos;    // row·m + column within the segment
  std::uint32_t group;  // the distinct keys numbered in increasing order: equal keys ⇔ equal groups
  std::uint32_t col;
  std::uint32_t level;  // the column's rank among the distinct levels (same order as the levels)
};

class SegmentLists {
 public:
  // `all`: sorted_entries of rows [0, rows); row_of[i]: the row of all[i]; d as in SegmentInput;
  // level_rank per column. Segment k holds rows [k·nd, (k+1)·nd); every column is present (FDF 0).
  void split(std::span<const Entry> all, const std::uint32_t* row_of, const double* d,
             const std::uint32_t* level_rank, std::size_t rows, std::size_t m, std::size_t nd);
  // Removes the values of columns < fdf (FDF only grows between splits).
  void drop_columns_below(std::size_t fdf);
  std::size_t segments() const { return size_.size(); }
  std::size_t fdf() const { return fdf_; }

  struct Table {
    int bits = 8;
    TableMode lut = TableMode::selective;
    const double* weight = nullptr;  // per column, eq. 1
  };
  // Segment k's table (2^b entries) and idx[pos] for its values at the current FDF, as
  // build_table; drops the columns < next_fdf on the way (for every segment, then the lists are at
  // next_fdf). Returns the number of non-empty buckets.
  int build(std::size_t k, std::size_t next_fdf, const Table& t, float* table, std::uint16_t* idx);
  // After build() of every segment with the same next_fdf.
  void advance(std::size_t next_fdf) { fdf_ = next_fdf > fdf_ ? next_fdf : fdf_; }

  // AVX-512 (lanes_supported()): the same tables and indices as build() for up to kLanes FDFs at
  // once, fdf[l] for lane l, increasing and all ≥ fdf(), in one pass over segment k whose lanes
  // each keep one FDF's bucketing state. It drops segment k's columns < fdf[0] on the way (for
  // every segment, then advance(fdf[0])); after it only build_lanes() may run until the next
  // split(). tables: lanes × 2^b entries; idx[pos·kLanes + l] for lane l's values (lane l reads
  // only positions of columns ≥ fdf[l]; the other slots hold junk).
  static constexpr std::size_t kLanes = 8;
  static bool lanes_supported();
  void build_lanes(std::size_t k, const std::size_t* fdf, std::size_t lanes, const Table& t, float* tables,
                   std::uint16_t* idx);

 private:
  std::size_t m_ = 0, nd_ = 0, fdf_ = 0;
  std::vector<ActiveEntry> entries_;      // segment k at [k·nd·m, …)
  std::vector<std::size_t> size_;         // values left per segment
  std::vector<std::uint32_t> groups_;     // per segment, f = 0..m: distinct keys among columns ≥ f
  std::vector<std::uint32_t> group_size_; // per segment, by group: values left
  std::vector<std::uint32_t> segment_of_row_, next_group_, group_max_col_;
  std::vector<std::int64_t> last_key_;
  bool group_sizes_stale_ = false;  // build_lanes() dropped values without group_size_
  // build_lanes: per group and lane, the group's values in that lane; the bucket closes, logged.
  std::vector<std::uint32_t> lane_count_;
  std::vector<double> close_sum_, close_norm_;
  std::vector<std::uint64_t> close_slot_;
};

}  // namespace bap::bapindex::impl
