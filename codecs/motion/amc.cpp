// Acclaim motion (AMC) reader and writer.
#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "base/error.h"
#include "codecs/motion/impl/text.h"
#include "codecs/motion/io.h"

namespace bap {

Motion parse_amc(std::string_view text, const std::string& name, const Skeleton& skel, const ReadOptions& opt) {
  if (text.size() > opt.max_file_bytes)
    throw InputError::whole_file(name, fmt::format("{} bytes, above the limit of {}", text.size(), opt.max_file_bytes));
  if (!(opt.fps > 0) || !std::isfinite(opt.fps)) throw UsageError(fmt::format("fps must be positive, not {}", opt.fps));
  impl::LineScanner sc(text, name, opt.max_line_bytes);
  Motion m;
  m.skeleton = skel;
  m.columns = make_columns(skel, opt.levels);
  m.fps = opt.fps;
  m.source = name;
  const std::size_t cols = m.columns.size();
  // first column of each bone in the row
  std::vector<std::size_t> first_col(skel.bones.size(), 0);
  {
    std::size_t c = 0;
    for (std::size_t b = 0; b < skel.bones.size(); ++b) {
      first_col[b] = c;
      c += skel.bones[b].dofs.size();
    }
  }
  std::size_t dof_bones = 0;
  for (const auto& b : skel.bones) dof_bones += b.dofs.empty() ? 0 : 1;

  bool degrees = true;
  std::vector<float> values;  // grows with the file, never with a claim
  std::vector<float> row(cols, 0.0f);
  std::vector<char> bone_seen(skel.bones.size(), 0);
  std::size_t seen_count = 0;
  long long frame = 0, first = 0, frames = 0;
  std::size_t frame_line = 0;
  bool in_frame = false;
  const double to_deg = 180.0 / M_PI;

  auto close_frame = [&] {
    if (seen_count != dof_bones) {
      std::string missing;
      for (std::size_t b = 0; b < skel.bones.size(); ++b)
        if (!skel.bones[b].dofs.empty() && !bone_seen[b]) missing += (missing.empty() ? "" : ", ") + skel.bones[b].name;
      throw InputError::at_line(name, frame_line,
                                fmt::format("frame {} is incomplete: no values for {} (truncated, or the AMC does not fit {})",
                                            frame, missing, skel.source));
    }
    values.insert(values.end(), row.begin(), row.end());
    ++frames;
  };

  std::vector<std::string_view> t;
  std::string_view line;
  while (sc.next(line)) {
    std::string_view l = impl::trim(line);
    if (l.empty() || l.front() == '#') continue;
    if (l.front() == ':') {
      if (in_frame) sc.fail("header keyword after the first frame");
      if (impl::iequals(l, ":DEGREES")) degrees = true;
      else if (impl::iequals(l, ":RADIANS")) degrees = false;
      continue;  // :FULLY-SPECIFIED and others
    }
    impl::split(l, t);
    long long fno;
    if (t.size() == 1 && impl::parse_int(t[0], fno)) {
      // Motion::first_frame is an int; the range check also keeps `frame + 1` below from overflowing.
      if (fno < std::numeric_limits<int>::min() || fno > std::numeric_limits<int>::max())
        sc.fail(fmt::format("frame number {} is out of range", fno));
      if (in_frame) close_frame();
      else first = fno;
      if (in_frame && fno != frame + 1)
        sc.fail(fmt::format("frame number {} out of order: expected {}", fno, frame + 1));
      frame = fno;
      frame_line = sc.line_no();
      in_frame = true;
      std::fill(bone_seen.begin(), bone_seen.end(), 0);
      seen_count = 0;
      continue;
    }
    if (!in_frame) sc.fail("values before the first frame number");
    int b = skel.find_bone(t[0]);
    if (b < 0) sc.fail(fmt::format("unknown bone '{}' (not in {})", t[0].substr(0, 64), skel.source));
    const Bone& bone = skel.bones[static_cast<std::size_t>(b)];
    if (bone_seen[static_cast<std::size_t>(b)]) sc.fail(fmt::format("bone '{}' given twice in frame {}", bone.name, frame));
    if (t.size() - 1 != bone.dofs.size())
      sc.fail(fmt::format("bone '{}' has {} values, its ASF dof line has {}", bone.name, t.size() - 1, bone.dofs.size()));
    for (std::size_t k = 0; k < bone.dofs.size(); ++k) {
      double v = impl::number_or_fail(sc, t[k + 1], bone.name);
      if (!degrees && is_rotation(bone.dofs[k])) v *= to_deg;
      if (std::fabs(v) > 3.0e38) sc.fail(fmt::format("value {} does not fit a float", v));
      row[first_col[static_cast<std::size_t>(b)] + k] = static_cast<float>(v);
    }
    bone_seen[static_cast<std::size_t>(b)] = 1;
    ++seen_count;
  }
  if (!in_frame) sc.fail("no frames (empty or truncated AMC)");
  close_frame();
  m.first_frame = static_cast<int>(first);
  m.X = Eigen::Map<const MotionMatrix>(values.data(), frames, static_cast<Eigen::Index>(cols));
  return m;
}

Motion read_amc(const std::filesystem::path& path, const Skeleton& skeleton, const ReadOptions& opt) {
  return parse_amc(read_text_file(path, opt.max_file_bytes), path.string(), skeleton, opt);
}

std::string format_amc(const Motion& m) {
  if (m.skeleton.convention != Skeleton::Convention::asf)
    throw UsageError("AMC output needs an ASF skeleton; " + m.source + " has a BVH skeleton");
  if (static_cast<std::size_t>(m.X.cols()) != m.skeleton.dof_count())
    throw UsageError(fmt::format("motion has {} columns, skeleton {} has {} dofs", m.X.cols(), m.skeleton.source,
                                 m.skeleton.dof_count()));
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "#!OML:ASF {}\n:FULLY-SPECIFIED\n:DEGREES\n", m.skeleton.source);
  for (Eigen::Index i = 0; i < m.X.rows(); ++i) {
    fmt::format_to(std::back_inserter(out), "{}\n", m.first_frame + i);
    Eigen::Index c = 0;
    for (const auto& bone : m.skeleton.bones) {
      if (bone.dofs.empty()) continue;
      fmt::format_to(std::back_inserter(out), "{}", bone.name);
      for (std::size_t k = 0; k < bone.dofs.size(); ++k, ++c)
        fmt::format_to(std::back_inserter(out), " {}", m.X(i, c));  // shortest text that reads back exactly
      out.push_back('\n');
    }
  }
  return fmt::to_string(out);
}

void write_amc(const std::filesystem::path& path, const Motion& m) { write_file_atomic(path, format_amc(m)); }

}  // namespace bap
