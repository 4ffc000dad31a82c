// Acclaim skeleton (ASF) reader.
#include <fmt/format.h>

#include <cmath>
#include <set>

#include "base/error.h"
#include "codecs/motion/impl/text.h"
#include "codecs/motion/io.h"

namespace bap {
namespace {

using impl::LineScanner;

bool valid_axis_order(std::string_view o) {
  if (o.size() != 3) return false;
  std::string u;
  for (char c : o) u += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u.find('X') != std::string::npos && u.find('Y') != std::string::npos && u.find('Z') != std::string::npos;
}

std::string upper(std::string_view s) {
  std::string u(s);
  for (auto& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}

Eigen::Vector3d read_vec3(const LineScanner& sc, const std::vector<std::string_view>& t, std::size_t from,
                          std::string_view what) {
  if (t.size() < from + 3) sc.fail(std::string(what) + " needs three numbers");
  return {impl::number_or_fail(sc, t[from], what), impl::number_or_fail(sc, t[from + 1], what),
          impl::number_or_fail(sc, t[from + 2], what)};
}

// "(-160.0" "20.0)" or "(-160.0 20.0)" tokens: numbers with the parentheses stripped.
void limit_numbers(std::vector<std::string_view>& toks) {
  std::vector<std::string_view> out;
  for (auto t : toks) {
    while (!t.empty() && t.front() == '(') t.remove_prefix(1);
    while (!t.empty() && t.back() == ')') t.remove_suffix(1);
    if (!t.empty()) out.push_back(t);
  }
  toks = out;
}

double limit_value(const LineScanner& sc, std::string_view tok) {
  if (impl::iequals(tok, "inf") || impl::iequals(tok, "+inf")) return std::numeric_limits<double>::infinity();
  if (impl::iequals(tok, "-inf")) return -std::numeric_limits<double>::infinity();
  return impl::number_or_fail(sc, tok, "limits");
}

}  // namespace

Skeleton parse_asf(std::string_view text, const std::string& name, const ReadOptions& opt) {
  if (text.size() > opt.max_file_bytes)
    throw InputError::whole_file(name, fmt::format("{} bytes, above the limit of {}", text.size(), opt.max_file_bytes));
  LineScanner sc(text, name, opt.max_line_bytes);
  Skeleton s;
  s.source = name;
  Bone root;
  root.name = "root";
  root.id = 0;
  s.bones.push_back(root);

  enum class Section { none, version, name, units, documentation, root, bonedata, hierarchy, other };
  Section sec = Section::none;
  bool saw_bonedata = false, saw_hierarchy = false, saw_root = false;
  bool in_bone = false, in_limits = false, in_hierarchy_block = false;
  Bone cur;
  std::size_t cur_line = 0, limits_seen = 0;
  std::vector<std::string_view> t;
  std::set<std::string> names{"root"};
  std::vector<std::pair<std::size_t, std::vector<std::string>>> hierarchy;  // line, tokens

  auto finish_bone = [&] {
    if (cur.name.empty()) sc.fail("bone ending here has no name");
    if (!names.insert(cur.name).second) sc.fail("duplicated bone '" + cur.name + "'");
    if (cur.limits.size() != cur.dofs.size()) {
      if (!cur.limits.empty())
        sc.fail(fmt::format("bone '{}' has {} dofs but {} limits", cur.name, cur.dofs.size(), cur.limits.size()));
      cur.limits.assign(cur.dofs.size(), Limit{});
    }
    double norm = cur.direction.norm();
    if (cur.length < 0) sc.fail("bone '" + cur.name + "' has a negative length");
    if (norm > 0) cur.direction /= norm;
    else if (cur.length > 0) sc.fail("bone '" + cur.name + "' has a zero direction");
    s.bones.push_back(cur);
  };

  std::string_view line;
  while (sc.next(line)) {
    std::string_view l = impl::trim(line);
    if (l.empty() || l.front() == '#') continue;
    impl::split(l, t);
    if (t[0].front() == ':') {
      if (in_bone) sc.fail("section starts inside a bone's begin/end block (missing 'end')");
      auto k = t[0];
      if (k == ":version") sec = Section::version;
      else if (k == ":name") {
        sec = Section::name;
        if (t.size() > 1) s.name = std::string(t[1]);
      } else if (k == ":units") sec = Section::units;
      else if (k == ":documentation") sec = Section::documentation;
      else if (k == ":root") { sec = Section::root; saw_root = true; }
      else if (k == ":bonedata") { sec = Section::bonedata; saw_bonedata = true; }
      else if (k == ":hierarchy") { sec = Section::hierarchy; saw_hierarchy = true; }
      else sec = Section::other;
      continue;
    }
    switch (sec) {
      case Section::none: sc.fail("text before the first ':' section; is this an ASF file?");
      case Section::version: case Section::name: case Section::documentation: case Section::other: break;
      case Section::units:
        if (t.size() < 2) sc.fail("units line needs a name and a value");
        if (t[0] == "mass") s.mass = impl::number_or_fail(sc, t[1], "mass");
        else if (t[0] == "length") {
          s.length_unit = impl::number_or_fail(sc, t[1], "length");
          if (!(s.length_unit > 0)) sc.fail("length unit must be positive");
        } else if (t[0] == "angle") {
          if (impl::iequals(t[1], "deg")) s.angle_in_degrees = true;
          else if (impl::iequals(t[1], "rad")) s.angle_in_degrees = false;
          else sc.fail("angle unit must be deg or rad, not '" + std::string(t[1]) + "'");
        }
        break;
      case Section::root:
        if (t[0] == "order") {
          s.root_order.clear();
          for (std::size_t i = 1; i < t.size(); ++i) {
            auto d = parse_dof(t[i]);
            if (!d) sc.fail("unknown root dof '" + std::string(t[i]) + "'");
            s.root_order.push_back(*d);
          }
        } else if (t[0] == "axis") {
          if (t.size() < 2 || !valid_axis_order(t[1])) sc.fail("root axis must be an order such as XYZ");
          s.root_axis_order = upper(t[1]);
        } else if (t[0] == "position") s.root_position = read_vec3(sc, t, 1, "root position");
        else if (t[0] == "orientation") s.root_orientation = read_vec3(sc, t, 1, "root orientation");
        break;
      case Section::bonedata: {
        if (!in_bone) {
          if (t[0] != "begin") sc.fail("expected 'begin' of a bone, found '" + std::string(t[0]) + "'");
          in_bone = true;
          in_limits = false;
          cur = Bone{};
          cur_line = sc.line_no();
          limits_seen = 0;
          break;
        }
        if (t[0] == "end") {
          finish_bone();
          in_bone = false;
          break;
        }
        if (in_limits && (t[0].front() == '(')) {
          limit_numbers(t);
          if (t.size() != 2) sc.fail("a limits line needs (lo hi)");
          cur.limits.push_back({limit_value(sc, t[0]), limit_value(sc, t[1])});
          ++limits_seen;
          break;
        }
        in_limits = false;
        if (t[0] == "id") {
          long long id;
          if (t.size() < 2 || !impl::parse_int(t[1], id)) sc.fail("bone id must be an integer");
          cur.id = static_cast<int>(id);
        } else if (t[0] == "name") {
          if (t.size() < 2) sc.fail("bone name missing");
          cur.name = std::string(t[1]);
        } else if (t[0] == "direction") cur.direction = read_vec3(sc, t, 1, "direction");
        else if (t[0] == "length") {
          if (t.size() < 2) sc.fail("bone length missing");
          cur.length = impl::number_or_fail(sc, t[1], "length");
        } else if (t[0] == "axis") {
          cur.axis_deg = read_vec3(sc, t, 1, "axis");
          if (!s.angle_in_degrees) cur.axis_deg *= 180.0 / M_PI;
          if (t.size() < 5 || !valid_axis_order(t[4])) sc.fail("bone axis needs an order such as XYZ after the angles");
          cur.axis_order = upper(t[4]);
        } else if (t[0] == "dof") {
          for (std::size_t i = 1; i < t.size(); ++i) {
            auto d = parse_dof(t[i]);
            if (!d) sc.fail("unknown dof '" + std::string(t[i]) + "'");
            for (auto e : cur.dofs)
              if (e == *d) sc.fail("dof '" + std::string(t[i]) + "' given twice");
            cur.dofs.push_back(*d);
          }
        } else if (t[0] == "limits") {
          in_limits = true;
          t.erase(t.begin());
          limit_numbers(t);
          if (t.size() != 2) sc.fail("a limits line needs (lo hi)");
          cur.limits.push_back({limit_value(sc, t[0]), limit_value(sc, t[1])});
        }
        (void)cur_line;
        break;
      }
      case Section::hierarchy:
        if (t[0] == "begin") { in_hierarchy_block = true; break; }
        if (t[0] == "end") { in_hierarchy_block = false; break; }
        if (!in_hierarchy_block) sc.fail("hierarchy line outside begin/end");
        {
          std::vector<std::string> row(t.begin(), t.end());
          hierarchy.emplace_back(sc.line_no(), std::move(row));
        }
        break;
    }
  }
  if (in_bone) sc.fail("file ends inside a bone's begin/end block (truncated?)");
  if (!saw_root) sc.fail("missing :root section");
  if (!saw_bonedata) sc.fail("missing :bonedata section");
  if (!saw_hierarchy) sc.fail("missing :hierarchy section (truncated?)");
  if (in_hierarchy_block) sc.fail("file ends inside the :hierarchy block (truncated?)");
  if (s.root_order.empty()) sc.fail("root has no 'order'");
  s.bones[0].dofs = s.root_order;
  s.bones[0].limits.assign(s.root_order.size(), Limit{});
  s.bones[0].axis_deg = s.root_orientation;
  s.bones[0].axis_order = s.root_axis_order;

  for (const auto& [ln, row] : hierarchy) {
    int p = s.find_bone(row[0]);
    if (p < 0) throw InputError::at_line(name, ln, "hierarchy names unknown bone '" + row[0] + "'");
    for (std::size_t i = 1; i < row.size(); ++i) {
      int c = s.find_bone(row[i]);
      if (c < 0) throw InputError::at_line(name, ln, "hierarchy names unknown bone '" + row[i] + "'");
      if (c == 0) throw InputError::at_line(name, ln, "root cannot be a child");
      if (s.bones[c].parent >= 0)
        throw InputError::at_line(name, ln, "bone '" + row[i] + "' has two parents");
      s.bones[c].parent = p;
      s.bones[p].children.push_back(c);
    }
  }
  // Depths from the root; a bone never reached is not in the tree.
  std::vector<int> stack{0};
  s.bones[0].depth = 1;
  std::vector<bool> seen(s.bones.size(), false);
  seen[0] = true;
  while (!stack.empty()) {
    int b = stack.back();
    stack.pop_back();
    for (int c : s.bones[b].children) {
      if (seen[c]) throw InputError::at_line(name, sc.line_no(), "hierarchy has a cycle at '" + s.bones[c].name + "'");
      seen[c] = true;
      s.bones[c].depth = s.bones[b].depth + 1;
      stack.push_back(c);
    }
  }
  for (std::size_t b = 1; b < s.bones.size(); ++b)
    if (!seen[b])
      throw InputError::at_line(name, sc.line_no(), "bone '" + s.bones[b].name + "' is not connected to the root in :hierarchy");
  s.metres_per_unit = 0.0254 / s.length_unit;  // Acclaim lengths: inches scaled by `length`
  s.unit_origin = Skeleton::UnitOrigin::file;
  s.unit_name = fmt::format("inch/{}", s.length_unit);
  s.convention = Skeleton::Convention::asf;
  return s;
}

Skeleton read_asf(const std::filesystem::path& path, const ReadOptions& opt) {
  return parse_asf(read_text_file(path, opt.max_file_bytes), path.string(), opt);
}

}  // namespace bap
