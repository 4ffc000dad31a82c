#pragma once
// Shared helpers for the BAP-Indexing tests: the real clips and small synthetic motions.
#include <cstring>
#include <map>
#include <string>

#include "codecs/bapindex/bapindex.h"
#include "codecs/motion/io.h"
#include "test_data.h"

namespace bap::test {

// A default clip by name ("02_03"), read once per process.
inline const Motion& clip(const std::string& name) {
  static std::map<std::string, Motion> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    const std::string subject = name.substr(0, name.find('_'));
    Motion m = read_motion(data_file(name + ".amc"), data_file(subject + ".asf"));
    it = cache.emplace(name, std::move(m)).first;
  }
  return it->second;
}

// A motion with no skeleton bones, m columns at the given levels and X from `rows`.
inline Motion synthetic(const std::vector<std::vector<float>>& rows, const std::vector<int>& levels,
                        std::vector<DofKind> dofs = {}) {
  Motion m;
  m.source = "synthetic";
  const std::size_t n = rows.size(), cols = levels.size();
  m.X.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < cols; ++c) m.X(Eigen::Index(i), Eigen::Index(c)) = rows[i][c];
  for (std::size_t c = 0; c < cols; ++c) {
    Column col;
    col.name = std::to_string(c);
    col.name.insert(0, 1, 'c');  // (GCC 12 warns falsely on "c" + string under -O3)
    col.level = levels[c];
    col.dof = dofs.empty() ? DofKind::rx : dofs[c];
    m.columns.push_back(col);
  }
  return m;
}

inline MotionMatrix decode_X(const Encoded& e, std::size_t n, std::size_t m) {
  MotionMatrix X(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(m));
  bapindex::decode(e.bytes, X, "test.bai");
  return X;
}

// A decode by one loop into a matrix pre-filled with −7, so that every value must be written.
inline MotionMatrix decode_with(const Encoded& e, const Motion& mo, bapindex::DecoderPath path, bool verify = true) {
  MotionMatrix X(mo.frames(), mo.dofs());
  X.setConstant(-7.0f);
  bapindex::DecodeOptions o;
  o.path = path;
  o.verify = verify;
  bapindex::decode(e.bytes, X, "test.bai", o);
  return X;
}

inline bool same_bits(const MotionMatrix& a, const MotionMatrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(float)) == 0;
}

}  // namespace bap::test
