// Biovision hierarchy (BVH) reader: HIERARCHY (any channel order, OFFSETs) and MOTION.
#include <fmt/format.h>

#include <cmath>

#include "base/error.h"
#include "codecs/motion/impl/text.h"
#include "codecs/motion/io.h"

namespace bap {
namespace {

std::optional<DofKind> bvh_channel(std::string_view c) {
  static const std::pair<const char*, DofKind> names[] = {
      {"Xposition", DofKind::tx}, {"Yposition", DofKind::ty}, {"Zposition", DofKind::tz},
      {"Xrotation", DofKind::rx}, {"Yrotation", DofKind::ry}, {"Zrotation", DofKind::rz}};
  for (auto& [n, k] : names)
    if (impl::iequals(c, n)) return k;
  return std::nullopt;
}

// Token stream over the HIERARCHY part, keeping line numbers.
struct Tokens {
  impl::LineScanner& sc;
  std::vector<std::string_view> line_tokens;
  std::size_t idx = 0;
  bool eof = false;

  std::string_view next(const char* what) {
    while (idx >= line_tokens.size()) {
      std::string_view l;
      if (!sc.next(l)) sc.fail(std::string("file ends where ") + what + " was expected (truncated?)");
      impl::split(l, line_tokens);
      idx = 0;
    }
    return line_tokens[idx++];
  }
  void expect(std::string_view word) {
    auto t = next(std::string(word).c_str());
    if (t != word) sc.fail(fmt::format("expected '{}', found '{}'", word, t.substr(0, 40)));
  }
};

}  // namespace

Motion parse_bvh(std::string_view text, const std::string& name, const ReadOptions& opt) {
  if (text.size() > opt.max_file_bytes)
    throw InputError::whole_file(name, fmt::format("{} bytes, above the limit of {}", text.size(), opt.max_file_bytes));
  impl::LineScanner sc(text, name, opt.max_line_bytes);
  Tokens tk{sc, {}, 0, false};
  Skeleton s;
  s.source = name;
  s.name = "bvh";
  s.convention = Skeleton::Convention::bvh;
  s.angle_in_degrees = true;
  if (opt.bvh_length_unit) {
    s.metres_per_unit = opt.bvh_length_unit->metres_per_unit;
    s.unit_origin = Skeleton::UnitOrigin::stated;
    s.unit_name = opt.bvh_length_unit->name;
  } else {
    s.metres_per_unit = 0.0254 / 0.45;  // CMU conversions keep the ASF units; other exporters: --length-unit
    s.unit_origin = Skeleton::UnitOrigin::assumed;
    s.unit_name = "inch/0.45";
  }

  tk.expect("HIERARCHY");
  auto root_kw = tk.next("ROOT");
  if (root_kw != "ROOT") sc.fail(fmt::format("expected 'ROOT', found '{}'", root_kw.substr(0, 40)));

  // Recursive descent with an explicit stack of open joints.
  struct Open { int bone; bool end_site; };
  std::vector<Open> stack;
  auto add_joint = [&](int parent) {
    Bone b;
    b.name = std::string(tk.next("a joint name"));
    if (s.find_bone(b.name) >= 0) sc.fail("duplicated joint '" + b.name + "'");
    b.parent = parent;
    b.id = static_cast<int>(s.bones.size());
    b.depth = parent < 0 ? 1 : s.bones[static_cast<std::size_t>(parent)].depth + 1;
    if (s.bones.size() >= 100000) sc.fail("more than 100000 joints");
    s.bones.push_back(std::move(b));
    int idx = static_cast<int>(s.bones.size() - 1);
    if (parent >= 0) s.bones[static_cast<std::size_t>(parent)].children.push_back(idx);
    tk.expect("{");
    stack.push_back({idx, false});
  };
  add_joint(-1);
  bool end_site_seen_in_frame = false;
  (void)end_site_seen_in_frame;
  while (!stack.empty()) {
    auto t = tk.next("a joint's contents or '}'");
    Open& top = stack.back();
    if (t == "}") {
      stack.pop_back();
    } else if (t == "OFFSET") {
      Eigen::Vector3d o;
      for (int k = 0; k < 3; ++k) o[k] = impl::number_or_fail(sc, tk.next("an OFFSET value"), "OFFSET");
      Bone& b = s.bones[static_cast<std::size_t>(top.bone)];
      b.length = o.norm();
      b.direction = b.length > 0 ? Eigen::Vector3d(o / b.length) : Eigen::Vector3d::Zero();
    } else if (t == "CHANNELS") {
      if (top.end_site) sc.fail("an End Site has no CHANNELS");
      long long n;
      if (!impl::parse_int(tk.next("a channel count"), n) || n < 0 || n > 6) sc.fail("CHANNELS count must be 0..6");
      Bone& b = s.bones[static_cast<std::size_t>(top.bone)];
      if (!b.dofs.empty()) sc.fail("CHANNELS given twice for '" + b.name + "'");
      for (long long k = 0; k < n; ++k) {
        auto c = tk.next("a channel name");
        auto d = bvh_channel(c);
        if (!d) sc.fail(fmt::format("unknown channel '{}'", c.substr(0, 40)));
        for (auto e : b.dofs)
          if (e == *d) sc.fail(fmt::format("channel '{}' given twice", c));
        b.dofs.push_back(*d);
      }
      b.limits.assign(b.dofs.size(), Limit{});
    } else if (t == "JOINT") {
      if (top.end_site) sc.fail("JOINT inside an End Site");
      add_joint(top.bone);
    } else if (t == "End") {
      if (top.end_site) sc.fail("End Site inside an End Site");
      tk.expect("Site");
      tk.expect("{");
      // An End Site is a point: a bone without channels, named after its joint.
      Bone b;
      b.name = s.bones[static_cast<std::size_t>(top.bone)].name + "_End";
      while (s.find_bone(b.name) >= 0) b.name += "_";
      b.parent = top.bone;
      b.id = static_cast<int>(s.bones.size());
      b.depth = s.bones[static_cast<std::size_t>(top.bone)].depth + 1;
      b.end_site = true;
      if (s.bones.size() >= 100000) sc.fail("more than 100000 joints");
      const int idx = static_cast<int>(s.bones.size());
      s.bones[static_cast<std::size_t>(top.bone)].children.push_back(idx);
      s.bones.push_back(std::move(b));
      stack.push_back({idx, true});
    } else {
      sc.fail(fmt::format("unexpected '{}' in HIERARCHY", t.substr(0, 40)));
    }
  }
  s.root_order = s.bones[0].dofs;

  tk.expect("MOTION");
  // "Frames: N" and "Frame Time: t", each on its own line.
  std::string_view line;
  std::vector<std::string_view> t;
  long long frames_claimed = -1;
  double frame_time = 0;
  while ((frames_claimed < 0 || frame_time <= 0) && sc.next(line)) {
    impl::split(line, t);
    if (t.empty()) continue;
    if (t[0] == "Frames:" && t.size() == 2) {
      if (!impl::parse_int(t[1], frames_claimed) || frames_claimed < 1) sc.fail("Frames: must be a positive integer");
    } else if (t[0] == "Frame" && t.size() == 3 && t[1] == "Time:") {
      frame_time = impl::number_or_fail(sc, t[2], "Frame Time");
      if (!(frame_time > 0)) sc.fail("Frame Time must be positive");
      if (!std::isfinite(1.0 / frame_time)) sc.fail(fmt::format("Frame Time {} is too small to give a frame rate", frame_time));
    } else {
      sc.fail("expected 'Frames: N' and 'Frame Time: T' after MOTION");
    }
  }
  if (frames_claimed < 0 || frame_time <= 0) sc.fail("file ends before 'Frames:' / 'Frame Time:' (truncated?)");

  Motion m;
  m.skeleton = s;
  m.columns = make_columns(s, opt.levels);
  m.source = name;
  double fps = 1.0 / frame_time;
  // ".0083333" is 120 fps; a rate below 0.5 fps is kept as it is rather than rounded to 0.
  if (std::round(fps) >= 1 && std::fabs(fps - std::round(fps)) < 0.01) fps = std::round(fps);
  m.fps = fps;
  const std::size_t cols = m.columns.size();
  std::vector<float> values;
  // Reserve from what the file can hold, never from the header's claim.
  values.reserve(std::min<std::size_t>(static_cast<std::size_t>(frames_claimed) * cols, text.size() / 2 + cols));
  long long frames = 0;
  while (sc.next(line)) {
    impl::split(line, t);
    if (t.empty()) continue;
    if (frames == frames_claimed) sc.fail(fmt::format("more frames than the {} that 'Frames:' declares", frames_claimed));
    if (t.size() != cols)
      sc.fail(fmt::format("frame {} has {} values, the HIERARCHY declares {} channels", frames + 1, t.size(), cols));
    for (auto tok : t) {
      double v = impl::number_or_fail(sc, tok, "channel value");
      if (std::fabs(v) > 3.0e38) sc.fail(fmt::format("value {} does not fit a float", v));
      values.push_back(static_cast<float>(v));
    }
    ++frames;
  }
  if (frames != frames_claimed)
    sc.fail(fmt::format("'Frames:' declares {} frames but the file holds {} (truncated?)", frames_claimed, frames));
  m.X = Eigen::Map<const MotionMatrix>(values.data(), frames, static_cast<Eigen::Index>(cols));
  return m;
}

Motion read_bvh(const std::filesystem::path& path, const ReadOptions& opt) {
  return parse_bvh(read_text_file(path, opt.max_file_bytes), path.string(), opt);
}

}  // namespace bap
