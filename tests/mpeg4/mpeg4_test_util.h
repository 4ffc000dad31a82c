#pragma once
// Shared helpers for the mpeg4 tests.
#include <cstring>
#include <map>
#include <string>

#include "base/checksum.h"
#include "base/error.h"
#include "codecs/motion/io.h"
#include "codecs/mpeg4/mpeg4.h"
#include "test_data.h"

namespace bap::test {

inline const Motion& clip(const std::string& name) {
  static std::map<std::string, Motion> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, read_motion(data_file(name + ".amc"))).first;
  return it->second;
}

inline bool bitwise_equal(const MotionMatrix& a, const MotionMatrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * static_cast<std::size_t>(a.size())) == 0;
}

inline MotionMatrix decode_fresh(const std::vector<std::byte>& bytes, const std::string& file = "test.m4b") {
  const StreamInfo info = mpeg4::stream_info(bytes, file);
  MotionMatrix X(info.frames, info.dofs);
  mpeg4::decode(bytes, X, file);
  return X;
}

// Container offsets (codecs/mpeg4/FORMAT.md), for tests that forge headers.
inline std::size_t payload_offset(std::size_t m, std::size_t segments) { return 60 + 11 * m + 4 * segments + 4 * segments * m; }
inline void reseal(std::vector<std::byte>& bytes) {
  const std::uint32_t sum = checksum32(std::span(bytes).first(bytes.size() - 4));
  std::memcpy(bytes.data() + bytes.size() - 4, &sum, 4);
}
template <class T>
void poke(std::vector<std::byte>& bytes, std::size_t at, T v) {
  std::memcpy(bytes.data() + at, &v, sizeof(T));
}
template <class T>
T peek(const std::vector<std::byte>& bytes, std::size_t at) {
  T v;
  std::memcpy(&v, bytes.data() + at, sizeof(T));
  return v;
}

// A synthetic motion on a real skeleton, for corner cases the clips lack.
inline Motion synthetic_like(const Motion& base, Eigen::Index frames) {
  Motion m;
  m.skeleton = base.skeleton;
  m.columns = base.columns;
  m.fps = base.fps;
  m.source = "synthetic";
  m.X = base.X.topRows(std::min(frames, base.frames()));
  if (frames > base.frames()) {
    MotionMatrix X(frames, base.dofs());
    for (Eigen::Index t = 0; t < frames; ++t) X.row(t) = base.X.row(t % base.frames());
    m.X = X;
  }
  return m;
}

}  // namespace bap::test
