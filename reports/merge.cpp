#include "reports/merge.h"

#include <fmt/format.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <functional>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "base/atomic_file.h"
#include "base/error.h"
#include "reports/compare.h"
#include "reports/csv.h"
#include "reports/distribution.h"
#include "reports/machine_report.h"
#include "reports/run_manifest.h"

namespace bap::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct ShardRun {
  fs::path dir;
  RunManifest m;
  int k = 1, n = 1;
  std::string kind;  // "tables" or "frontier": the command that made it
  std::string cpu_key, cpu_name;
};

ShardRun load_shard(const fs::path& dir) {
  ShardRun s;
  s.dir = dir;
  s.kind = fs::exists(dir / "frontier.csv") ? "frontier" : "tables";
  const RunManifest m = read_manifest(dir, "`bapbench tables` or `frontier`");
  const std::string mjp = (dir / "machine.json").string();
  auto bad = [&](const std::string& what) { return InputError::whole_file(mjp, what); };
  for (const auto& d : m.data)
    if (!d.index) throw bad("a data entry has no corpus index (made by a bapbench without --shard?)");
  if (!m.corpus) throw bad("has no corpus fingerprint (made by a bapbench without --shard?)");
  if (!m.shard) throw bad("has no shard {k, n, clips}");
  s.k = m.shard->k;
  s.n = m.shard->n;
  // The CPU type: shards of one type make one run; several types make a comparison.
  s.cpu_key = m.cpu_key();
  s.cpu_name = m.cpu_name();
  s.m = m;
  return s;
}

std::string where(const ShardRun& s) { return fmt::format("{} ({} shard {}/{})", s.dir.string(), s.kind, s.k, s.n); }

// Everything that must agree across shards, in the order a user would fix it.
void check_agree(const std::vector<ShardRun>& shards) {
  const ShardRun& a = shards.front();
  for (const auto& b : shards) {
    if (b.kind != a.kind)
      throw UsageError(fmt::format("{} was made by `bapbench {}` and {} by `bapbench {}`; merge the shards of one command",
                                   where(a), a.kind, where(b), b.kind));
    if (b.m.git_commit != a.m.git_commit)
      throw UsageError(fmt::format("commit differs: {} is {}, {} is {}; merge shards of one commit", where(a),
                                   a.m.git_commit, where(b), b.m.git_commit));
    // A shard cut short by --time-limit lacks clips: a merge of it would pass for the whole corpus.
    if (b.m.cut_short())
      throw UsageError(fmt::format("{} was cut short by --time-limit ({} units skipped, listed in its summary.md); "
                                   "run that shard again without the limit", where(b),
                                   b.m.time_limit->skipped.size()));
    const json &oa = a.m.options, &ob = b.m.options;
    std::set<std::string> keys;
    for (auto it = oa.begin(); it != oa.end(); ++it) keys.insert(it.key());
    for (auto it = ob.begin(); it != ob.end(); ++it) keys.insert(it.key());
    for (const auto& key : keys) {
      // Per shard by design (its slice, its folder), what the machine offered rather than what was
      // asked (recorded per shard, and per row in the tables), or what only shows the results.
      static const std::set<std::string> per_shard = {"shard", "out", "force", "keep-going", "decode_cpu_time_meter",
                                                      "plots", "no-plots", "json", "progress", "time-limit"};
      if (per_shard.count(key)) continue;
      const std::string va = oa.contains(key) ? oa[key].dump() : "(absent)";
      const std::string vb = ob.contains(key) ? ob[key].dump() : "(absent)";
      if (va != vb)
        throw UsageError(fmt::format("options differ: {} is {} in {} and {} in {}", key, va, where(a), vb, where(b)));
    }
    const ManifestCorpus &ca = *a.m.corpus, &cb = *b.m.corpus;  // load_shard refused a shard without one
    if (cb.fingerprint != ca.fingerprint || cb.clips != ca.clips || cb.source != ca.source)
      throw UsageError(fmt::format("data differs: {} and {} were cut from different corpora (fingerprint {} of {} clips "
                                   "against {} of {}: files, sizes or labels differ)",
                                   where(a), where(b), ca.fingerprint, ca.clips, cb.fingerprint, cb.clips));
    if (b.n != a.n)
      throw UsageError(fmt::format("shard counts differ: {} and {}; merge the shards of one --shard K/N split", where(a), where(b)));
    if (b.m.folders != a.m.folders)
      throw UsageError(fmt::format("frame-rate folders differ: {} has {}, {} has {}", where(a), json(a.m.folders).dump(),
                                   where(b), json(b.m.folders).dump()));
  }
}

void check_complete(const std::vector<ShardRun>& group, const std::string& cpu) {
  const int n = group.front().n;
  std::map<int, const ShardRun*> seen;
  for (const auto& s : group) {
    auto [it, fresh] = seen.emplace(s.k, &s);
    if (!fresh)
      throw UsageError(fmt::format("shard {}/{} is given twice on {}: {} and {}", s.k, n, cpu, it->second->dir.string(),
                                   s.dir.string()));
  }
  std::string missing;
  for (int k = 1; k <= n; ++k)
    if (!seen.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  if (!missing.empty())
    throw UsageError(fmt::format("shards {} of {} are missing on {} (decode costs of different CPU types never share "
                                 "a table: run every shard of a split on one CPU type)",
                                 missing, n, cpu));
  std::size_t clips = 0;
  for (const auto& s : group) clips += s.m.shard->clips;
  const std::size_t corpus = group.front().m.corpus->clips;
  if (clips != corpus)
    throw UsageError(fmt::format("the shards on {} hold {} clips, their corpus {}", cpu, clips, corpus));
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name.empty() || name[0] == '.' || name.find(".tmp.") != std::string::npos) continue;
    out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// False when every shard ran with --no-plots (machine.json's options): the merge then draws none of
// the per-clip frontier pictures the shards went without.
bool drew_plots(const std::vector<ShardRun>& group) {
  auto value = [](const json& o, const char* key) -> std::optional<bool> {
    if (!o.contains(key)) return std::nullopt;
    const json& v = o[key].is_object() ? o[key].value("value", json()) : o[key];
    return v.is_boolean() ? std::optional<bool>(v.get<bool>()) : std::nullopt;
  };
  for (const auto& s : group)
    if (value(s.m.options, "no-plots") != true && value(s.m.options, "plots") != false) return true;
  return false;
}

bool has_column(const CsvTable& t, const std::string& c) {
  return std::find(t.header().begin(), t.header().end(), c) != t.header().end();
}

}  // namespace

CsvTable merge_rows_by_clip(const std::vector<fs::path>& parts, const std::map<std::string, std::size_t>& index) {
  if (parts.empty()) throw UsageError("no CSV files to merge");
  std::vector<CsvTable> tables;
  for (const auto& p : parts) tables.push_back(read_csv(p));
  std::size_t first_i = 0;  // the header: the first part with rows
  while (first_i + 1 < tables.size() && tables[first_i].rows().empty()) ++first_i;
  const CsvTable& first = tables[first_i];
  for (std::size_t i = 0; i < tables.size(); ++i)
    if (tables[i].header() != first.header() && !tables[i].rows().empty())
      throw UsageError(fmt::format("{} and {} have different columns", parts[first_i].string(), parts[i].string()));
  struct Row {
    std::size_t index;
    const std::vector<std::string>* cells;
  };
  std::vector<Row> rows;
  for (std::size_t i = 0; i < tables.size(); ++i) {
    if (tables[i].rows().empty()) continue;
    const std::size_t clip_col = tables[i].column("clip");
    for (std::size_t r = 0; r < tables[i].rows().size(); ++r) {
      const auto& cells = tables[i].rows()[r];
      auto it = index.find(cells.at(clip_col));
      if (it == index.end())
        throw InputError::at_line(parts[i].string(), r + 2,
                                  "clip '" + cells.at(clip_col) + "' is not in the shards' machine.json data");
      rows.push_back({it->second, &cells});
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.index < b.index; });
  CsvTable out(first.header());
  for (const auto& r : rows) {
    for (const auto& c : *r.cells) out.cell(c);
    out.end_row();
  }
  return out;
}

namespace {

// Bytes set aside while the parts are read, copied out in corpus order: a file in the output folder,
// unlinked at once, so that nothing is left behind whatever happens.
class Spool {
 public:
  explicit Spool(const fs::path& dir) {
    static unsigned counter = 0;
    const fs::path p = dir / (".merge-spool.tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++));
    fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd_ < 0) throw IoError(p.string(), std::string("cannot create temporary file: ") + std::strerror(errno));
    ::unlink(p.c_str());
    where_ = p.string();
  }
  ~Spool() { ::close(fd_); }
  Spool(const Spool&) = delete;
  Spool& operator=(const Spool&) = delete;
  std::uint64_t size() const { return size_; }
  void write(std::string_view t) {
    while (!t.empty()) {
      const ssize_t w = ::pwrite(fd_, t.data(), t.size(), static_cast<off_t>(size_));
      if (w < 0 && errno == EINTR) continue;
      if (w < 0) throw IoError(where_, std::string("write failed: ") + std::strerror(errno));
      size_ += static_cast<std::uint64_t>(w);
      t.remove_prefix(static_cast<std::size_t>(w));
    }
  }
  void copy(std::uint64_t off, std::uint64_t len, StreamedFile& out) const {
    std::string buf(std::min<std::uint64_t>(len, 1 << 16), '\0');
    while (len > 0) {
      const ssize_t r = ::pread(fd_, buf.data(), std::min<std::uint64_t>(len, buf.size()), static_cast<off_t>(off));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) throw IoError(where_, std::string("read failed: ") + (r < 0 ? std::strerror(errno) : "short file"));
      out.write(std::string_view(buf.data(), static_cast<std::size_t>(r)));
      off += static_cast<std::uint64_t>(r);
      len -= static_cast<std::uint64_t>(r);
    }
  }

 private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::string where_;
};

// Consecutive entries of one clip, as a byte range of the spool: the whole index of a streamed merge.
struct Range {
  std::size_t index;  // the clip's corpus position
  std::uint64_t off, len;
};

// Spools `text` as the next entry of clip `index`; joins the last range when it ends the spool (the
// same clip again), with `joiner` between the two.
void spool_entry(Spool& spool, std::vector<Range>& ranges, std::size_t index, std::string_view text, std::string_view joiner) {
  if (!ranges.empty() && ranges.back().index == index && ranges.back().off + ranges.back().len == spool.size()) {
    spool.write(joiner);
    spool.write(text);
    ranges.back().len += joiner.size() + text.size();
    return;
  }
  ranges.push_back({index, spool.size(), text.size()});
  spool.write(text);
}

// Stable: one clip's entries keep the parts' order, then their own (merge_rows_by_clip's rule).
void sort_ranges(std::vector<Range>& ranges) {
  std::stable_sort(ranges.begin(), ranges.end(), [](const Range& a, const Range& b) { return a.index < b.index; });
}

std::string csv_line(const std::vector<std::string>& cells) {
  std::string o;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) o += ',';
    o += csv_escape(cells[i]);
  }
  return o + "\r\n";  // CsvTable::to_string's line
}

// nlohmann's dump of `v` as it stands `depth` indents deep in a dump(indent) of its document.
std::string dump_at(const json& v, int indent, int depth) {
  const std::string text = v.dump(indent);
  const std::string pad(static_cast<std::size_t>(indent * depth), ' ');
  std::string o;
  o.reserve(text.size() + text.size() / 8);
  for (char c : text) {  // a dump has no raw newline inside a string: each one starts a line
    o += c;
    if (c == '\n') o += pad;
  }
  return o;
}

bool per_clip(const json& v) {
  if (!v.is_array() || v.empty()) return false;
  for (const auto& e : v)
    if (!e.is_object() || !e.contains("clip") || !e["clip"].is_string()) return false;
  return true;
}

}  // namespace

std::size_t write_rows_by_clip(const fs::path& target, const std::vector<fs::path>& parts,
                               const std::map<std::string, std::size_t>& index) {
  if (parts.empty()) throw UsageError("no CSV files to merge");
  Spool spool(target.parent_path());
  std::vector<Range> ranges;
  std::optional<std::vector<std::string>> header;  // the first part with rows
  std::size_t header_i = 0, rows = 0;
  std::vector<std::string> last_header, row;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    CsvReader r(parts[i]);
    std::vector<std::string> h;
    if (!r.next(h)) throw InputError::whole_file(parts[i].string(), "empty CSV (no header row)");
    std::size_t clip_col = 0;
    for (std::size_t n = 0; r.next(row); ++n) {
      if (row.size() != h.size())
        throw InputError::at_line(parts[i].string(), n + 2,
                                  fmt::format("row has {} fields, the header has {}", row.size(), h.size()));
      if (n == 0) {
        if (!header) {
          header = h;
          header_i = i;
        } else if (h != *header) {
          throw UsageError(fmt::format("{} and {} have different columns", parts[header_i].string(), parts[i].string()));
        }
        const auto c = std::find(h.begin(), h.end(), "clip");
        if (c == h.end()) throw InputError::at_line(parts[i].string(), 1, "no column 'clip' in the header");
        clip_col = static_cast<std::size_t>(c - h.begin());
      }
      const auto it = index.find(row[clip_col]);
      if (it == index.end())
        throw InputError::at_line(parts[i].string(), n + 2,
                                  "clip '" + row[clip_col] + "' is not in the shards' machine.json data");
      spool_entry(spool, ranges, it->second, csv_line(row), "");
      ++rows;
    }
    last_header = std::move(h);
  }
  sort_ranges(ranges);
  StreamedFile out(target);
  out.write(csv_line(header ? *header : last_header));
  for (const auto& g : ranges) spool.copy(g.off, g.len, out);
  out.commit();
  return rows;
}

json write_json_by_clip(const fs::path& target, const std::vector<fs::path>& parts,
                        const std::map<std::string, std::size_t>& index, const std::set<std::string>& first_wins,
                        int indent, const std::function<void(json&)>& edit) {
  if (parts.empty()) throw UsageError("no JSON files to merge");
  struct Key {
    bool clips = false;                          // an array of per-clip entries in some part
    json first;                                  // the first part's value when not per clip (null: absent)
    std::optional<std::size_t> differs, not_clip;  // the first part that differs from it / holds no clip entries
    std::vector<Range> ranges;
  };
  std::map<std::string, Key> keys;  // sorted as nlohmann sorts an object's keys
  json small = json::object();      // every value that is not per clip
  Spool spool(target.parent_path());
  const std::string pad(static_cast<std::size_t>(2 * indent), ' ');
  for (std::size_t i = 0; i < parts.size(); ++i) {
    json doc;  // one part parsed at a time
    try {
      doc = json::parse(read_text_file(parts[i], 1 << 28));
    } catch (const json::exception& e) {
      throw InputError::whole_file(parts[i].string(), std::string("not valid JSON: ") + e.what());
    }
    if (!doc.is_object()) throw InputError::whole_file(parts[i].string(), "is not a JSON object");
    for (auto it = doc.begin(); it != doc.end(); ++it) keys[it.key()];
    for (auto& [key, k] : keys) {
      const auto found = doc.find(key);
      const json* v = found == doc.end() ? nullptr : &*found;
      if (first_wins.count(key)) {
        if (i == 0 && v) small[key] = *v;
        continue;
      }
      if (v && per_clip(*v)) {
        k.clips = true;
        for (const auto& e : *v) {
          const auto at = index.find(e["clip"].get<std::string>());
          if (at == index.end())
            throw InputError::whole_file(parts[i].string(), "clip '" + e["clip"].get<std::string>() +
                                                                "' is not in the shards' machine.json data");
          spool_entry(spool, k.ranges, at->second, pad + dump_at(e, indent, 2), ",\n");
        }
        continue;
      }
      if (v && !(v->is_array() && v->empty()) && !k.not_clip) k.not_clip = i;
      const json value = v ? *v : json();
      if (i == 0) k.first = value;
      else if (value != k.first && !k.differs) k.differs = i;
    }
  }
  for (auto& [key, k] : keys) {
    if (first_wins.count(key)) continue;
    if (!k.clips) {
      if (k.differs)
        throw UsageError(fmt::format("{} and {} differ in '{}', which is not per clip", parts.front().string(),
                                     parts[*k.differs].string(), key));
      small[key] = k.first;
    } else if (k.not_clip) {
      throw InputError::whole_file(parts[*k.not_clip].string(), "an entry of '" + key + "' has no clip");
    }
  }
  if (edit) edit(small);

  // The document as nlohmann's dump(indent) writes it: keys sorted, per-clip entries from the spool.
  std::map<std::string, const Key*> out_keys;
  for (auto it = small.begin(); it != small.end(); ++it) out_keys[it.key()] = nullptr;
  for (auto& [key, k] : keys)
    if (k.clips && !small.contains(key)) {
      sort_ranges(k.ranges);
      out_keys[key] = &k;
    }
  StreamedFile out(target);
  const std::string pad1(static_cast<std::size_t>(indent), ' ');
  if (out_keys.empty()) out.write("{}");
  else out.write("{\n");
  std::size_t n = 0;
  for (const auto& [key, k] : out_keys) {
    out.write(pad1 + json(key).dump() + ": ");
    if (!k) {
      out.write(dump_at(small[key], indent, 1));
    } else {
      out.write("[\n");
      for (std::size_t r = 0; r < k->ranges.size(); ++r) {
        if (r) out.write(",\n");
        spool.copy(k->ranges[r].off, k->ranges[r].len, out);
      }
      out.write("\n" + pad1 + "]");
    }
    out.write(++n < out_keys.size() ? ",\n" : "\n}");
  }
  out.write("\n");
  out.commit();
  return small;
}

namespace {

std::string slug(const std::string& s) {
  std::string o;
  for (unsigned char c : s) {
    if (std::isalnum(c)) o += static_cast<char>(std::tolower(c));
    else if (!o.empty() && o.back() != '-') o += '-';
  }
  while (!o.empty() && o.back() == '-') o.pop_back();
  return o.empty() ? "cpu" : o;
}

std::string num(double v, int p = 3) { return format_number(v, p); }
std::string g4(const std::string& cell) { return fmt::format("{:.4g}", std::stod(cell)); }  // 4 significant digits

struct MergedFolder {
  std::string name;
  std::optional<CsvTable> table1, table2;
  std::vector<std::pair<std::string, MergedFrontier>> frontiers;  // subfolders holding a frontier (tables' reduced one)
  std::set<std::string> not_merged;  // other subfolders: not per-clip tables
};

// What was joined: the shards, their machines and the skipped files.
std::string shards_md(const std::vector<ShardRun>& group, const RunManifest& mj, const MergeOptions& opt) {
  const ShardRun& a = group.front();
  const bool frontier = a.kind == "frontier";
  std::string o = frontier ? "# bapbench merge: frontier\n\n" : "# bapbench merge\n\n";
  o += fmt::format("`{}` joined {} `{}` shards of commit {} made on {}, cut from a corpus of {} clips ({}, fingerprint {}). "
                   "{} are those of one run over the whole corpus; each timing comes from the shard that measured its "
                   "clip, on the machine named below.\n\n",
                   opt.command.empty() ? std::string("bapbench merge") : opt.command, group.size(), a.kind,
                   a.m.git_commit.substr(0, 12), a.cpu_name, mj.corpus->clips, mj.corpus->source, mj.corpus->fingerprint,
                   frontier ? "Bytes, errors, settings, Pareto sets and the equal-error table"
                            : "Sizes, DEF and the chosen QCPs");
  o += "| shard | folder | CPU | clips | elapsed s | date |\n|---|---|---|---:|---:|---|\n";
  for (const auto& s : group)
    o += fmt::format("| {}/{} | `{}` | {} | {} | {} | {} |\n", s.k, s.n, s.dir.string(), s.cpu_name,
                     s.m.shard->clips, s.m.elapsed_s ? num(*s.m.elapsed_s, 1) : "?", s.m.date.empty() ? "?" : s.m.date);
  if (!mj.skipped.empty()) {
    o += "\n## Skipped files (--keep-going)\n\n";
    for (const auto& s : mj.skipped) o += "- `" + s.error + "`\n";
  }
  return o;
}

// The distributions and Table 2 of each frame-rate folder, and the frontiers merged in its subfolders.
std::string tables_md(const std::vector<MergedFolder>& folders, const CsvTable& dist, const std::vector<std::string>& pictures) {
  std::string o;
  for (const auto& f : folders) {
    o += fmt::format("\n## `{}/`: across motions\n\n", f.name);
    o += "| codec | metric | clips | p10 | median | p90 | source |\n|---|---|---:|---:|---:|---:|---|\n";
    for (std::size_t r = 0; r < dist.rows().size(); ++r) {
      if (dist.at(r, "folder") != f.name) continue;
      o += fmt::format("| {} | {} ({}) | {}{} | {} | {} | {} | {} |\n", dist.at(r, "codec"), dist.at(r, "metric"),
                       dist.at(r, "unit"), dist.at(r, "clips"),
                       dist.at(r, "missing") == "0" ? "" : " (" + dist.at(r, "missing") + " n/a)", g4(dist.at(r, "p10")),
                       g4(dist.at(r, "median")), g4(dist.at(r, "p90")), dist.at(r, "source"));
    }
    for (const auto& sub : f.not_merged)
      o += fmt::format("\n`{}/{}/` is not merged: its tables span the clips of one shard; see each shard's folder.\n",
                       f.name, sub);
    std::string pics;
    for (const auto& p : pictures)
      if (p.rfind("distribution_" + f.name + "_", 0) == 0 && p.size() > 4 && p.compare(p.size() - 4, 4, ".png") == 0)
        pics += fmt::format("![{}]({})\n", p, p);
    if (!pics.empty()) o += "\n" + pics;
    if (f.table2) {
      const CsvTable& t = *f.table2;
      o += "\n| motion | frames | raw B | MPEG-4 B | b=8 feasible | b=8 B | b=8 DEF cm | packed b / B | MPEG-4 DEF cm |\n"
           "|---|---:|---:|---:|---|---:|---:|---|---:|\n";
      auto v = [&](std::size_t r, const char* c) { return has_column(t, c) ? t.at(r, c) : std::string("?"); };
      for (std::size_t r = 0; r < t.rows().size(); ++r)
        o += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} / {} | {} |\n", v(r, "motion"), v(r, "frames"),
                         v(r, "raw_bytes"), v(r, "mpeg4_bytes"), v(r, "bai8_feasible"), v(r, "bai8_bytes"),
                         v(r, "bai8_def_cm"), v(r, "bai_packed_bits"), v(r, "bai_packed_bytes"), v(r, "mpeg4_def_cm"));
    }
    for (const auto& [sub, fr] : f.frontiers) {
      std::vector<std::string> pics;
      for (const auto& p : fr.pictures) pics.push_back(fmt::format("{}/{}/{}", f.name, sub, p));
      o += '\n';
      o += merged_frontier_markdown(fr, pics,
                             fmt::format("`{}/{}/`: the frontier of every clip (`frontier.csv`)", f.name, sub));
    }
  }
  return o;
}

// A tables run: each frame-rate folder's per-clip tables, the distributions across motions. Returns
// the summary's body.
std::string merge_tables(const fs::path& out, const std::vector<ShardRun>& group, const std::map<std::string, std::size_t>& index,
                         const json& merged, const MergeOptions& opt, const std::string& commit,
                         std::vector<std::string>& pictures) {
  const ShardRun& base = group.front();
  std::vector<MergedFolder> folders;
  for (const auto& fj : base.m.folders) {
    MergedFolder mf;
    mf.name = fj;
    const fs::path od = out / mf.name;
    fs::create_directories(od);
    remove_stale_temporaries(od);
    std::map<std::string, std::vector<std::pair<const ShardRun*, fs::path>>> files;
    for (const auto& s : group)
      for (const auto& name : files_in(s.dir / mf.name)) files[name].push_back({&s, s.dir / mf.name / name});
    std::set<std::string> subfolders;
    for (const auto& s : group) {
      std::error_code ec;
      if (fs::is_directory(s.dir / mf.name, ec))
        for (const auto& e : fs::directory_iterator(s.dir / mf.name))
          if (e.is_directory()) subfolders.insert(e.path().filename().string());
    }
    for (const auto& sub : subfolders) {
      // A frontier (tables' reduced one) in every shard merges like a frontier shard; anything else stays.
      std::vector<fs::path> parts;
      for (const auto& s : group)
        if (fs::exists(s.dir / mf.name / sub / "frontier.csv")) parts.push_back(s.dir / mf.name / sub);
      if (parts.size() == group.size())
        mf.frontiers.push_back({sub, merge_frontier(od / sub, parts, index, merged, opt.plots && drew_plots(group), commit)});
      else
        mf.not_merged.insert(sub);
    }
    for (const auto& sub : mf.not_merged)
      fmt::print(stderr, "bapbench merge: {}/{}/ of the shards is not merged (not per-clip tables); it stays in each shard\n",
                 mf.name, sub);
    for (const auto& [name, parts] : files) {
      const bool csv = name.size() > 4 && name.compare(name.size() - 4, 4, ".csv") == 0;
      std::optional<CsvTable> first;
      if (csv) first = read_csv(parts.front().second);
      if (csv && has_column(*first, "clip")) {
        std::vector<fs::path> paths;
        for (const auto& part : parts) paths.push_back(part.second);
        CsvTable t = merge_rows_by_clip(paths, index);
        t.write(od / name);
        if (name == "table1.csv") mf.table1 = std::move(t);
        else if (name == "table2.csv") mf.table2 = std::move(t);
        continue;
      }
      if (name == "provenance.csv" && csv && has_column(*first, "code") && has_column(*first, "text")) {
        // Each shard's legend numbers its own codes: the union, and a code two shards spell differently
        // keeps both texts, each naming its shard, so no cell's source is lost.
        std::map<std::string, std::vector<std::pair<std::string, std::string>>> by_code;  // code -> (kind, text)
        std::vector<std::string> order;
        for (const auto& [shard, path] : parts) {
          CsvTable lt = read_csv(path);
          for (std::size_t r = 0; r < lt.rows().size(); ++r) {
            const std::string code = lt.at(r, "code"), text = lt.at(r, "text");
            const std::string kind = has_column(lt, "kind") ? lt.at(r, "kind") : std::string();
            auto& v = by_code[code];
            if (v.empty()) order.push_back(code);
            bool seen = false;
            for (const auto& kt : v) seen = seen || kt.second == text;
            if (!seen) v.push_back({kind, text});
            (void)shard;
          }
        }
        CsvTable legend({"code", "kind", "text"});
        for (const auto& code : order) {
          const auto& v = by_code[code];
          for (std::size_t i = 0; i < v.size(); ++i) {
            legend.cell(code).cell(v[i].first);
            legend.cell(v.size() == 1 ? v[i].second : fmt::format("(one of {} shard texts) {}", v.size(), v[i].second));
            legend.end_row();
          }
        }
        legend.write(od / name);
        continue;
      }
      if (name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0) {  // energy.json: cells per clip
        std::vector<fs::path> paths;
        for (const auto& part : parts) paths.push_back(part.second);
        write_json_by_clip(od / name, paths, index, {}, 2);
        continue;
      }
      const auto bytes = read_binary_file(parts.front().second, kDefaultMaxFileBytes);
      for (std::size_t i = 1; i < parts.size(); ++i)
        if (read_binary_file(parts[i].second, kDefaultMaxFileBytes) != bytes)
          throw UsageError(fmt::format("{} and {} differ and have no clip column to merge by", parts[0].second.string(),
                                       parts[i].second.string()));
      write_file_atomic(od / name, bytes);
    }
    folders.push_back(std::move(mf));
  }

  // Distributions across motions.
  std::vector<FolderFigures> figures;
  for (const auto& f : folders)
    if (f.table1 && f.table2) figures.push_back(folder_figures(f.name, *f.table1, *f.table2));
  const CsvTable dist = distribution_table(figures);
  dist.write(out / "distribution.csv");
  distribution_values_table(figures).write(out / "distribution_values.csv");
  if (opt.plots) pictures = plot_distributions(out, figures);
  for (const auto& f : folders)
    for (const auto& [sub, fr] : f.frontiers)
      for (const auto& p : fr.pictures) pictures.push_back(fmt::format("{}/{}/{}", f.name, sub, p));

  return tables_md(folders, dist, pictures) +
         "\nThe per-clip tables (`table1.csv`, `table2.csv`, `table3.csv`, figures) beside this page are those of one run; "
         "`distribution.csv` holds the rows above and `distribution_values.csv` the value of every motion behind them. "
         "Percentiles interpolate linearly between order statistics.\n";
}

// A frontier run: frontier.csv, frontier.json and frontier_equal_error.csv of every clip. Returns the summary's body.
std::string merge_frontier_run(const fs::path& out, const std::vector<ShardRun>& group,
                               const std::map<std::string, std::size_t>& index, const json& merged,
                               const MergeOptions& opt, const std::string& commit, std::vector<std::string>& pictures) {
  std::vector<fs::path> parts;
  for (const auto& s : group) parts.push_back(s.dir);
  const MergedFrontier fr = merge_frontier(out, parts, index, merged, opt.plots && drew_plots(group), commit);
  pictures = fr.pictures;
  const std::string no_pictures =
      opt.plots && !drew_plots(group) ? "No pictures: the shards ran with `--no-plots`.\n\n" : "";
  return fmt::format("\n{}", merged_frontier_markdown(fr, fr.pictures, "The frontier of every clip")) + no_pictures +
         "`frontier.csv`, `frontier.json` and `frontier_equal_error.csv` beside this page are those of one run, rows in "
         "corpus order; the Pareto flags and equal-error cells compare the points of one clip only, so each is the one "
         "its shard computed.\n";
}

// One CPU type: the shards back into one run in `out`.
void merge_group(const fs::path& out, std::vector<ShardRun> group, const MergeOptions& opt, MergeResult& res,
                 const std::string& rel) {
  std::sort(group.begin(), group.end(), [](const auto& a, const auto& b) { return a.k < b.k; });
  const ShardRun& base = group.front();
  const std::string commit = base.m.git_commit;
  const std::string previous = results_commit(out);
  if (!previous.empty() && previous != commit && !opt.force)
    throw UsageError(fmt::format("{} holds results of commit {}, these shards are {}; use another OUT or pass --force",
                                 out.string(), previous, commit));

  // Data: every clip once, in corpus order.
  std::vector<ManifestClip> data;
  std::vector<ManifestSkipped> skipped;
  std::map<std::string, std::string> owner;
  std::set<std::pair<std::string, std::string>> skipped_seen;
  for (const auto& s : group) {
    for (const auto& d : s.m.data) {
      auto [it, fresh] = owner.emplace(d.clip, s.dir.string());
      if (!fresh)
        throw UsageError(fmt::format("clip {} is in two shards: {} and {}", it->first, it->second, s.dir.string()));
      data.push_back(d);
    }
    for (const auto& k : s.m.skipped)
      if (skipped_seen.insert({k.path, k.error}).second) skipped.push_back(k);
  }
  std::stable_sort(data.begin(), data.end(), [](const ManifestClip& a, const ManifestClip& b) { return *a.index < *b.index; });
  std::map<std::string, std::size_t> index;
  for (const auto& d : data) index[d.clip] = *d.index;

  fs::create_directories(out);
  remove_stale_temporaries(out);
  const std::string merged_date = utc_now_iso8601();
  const json merged = {{"date", merged_date}, {"command", opt.command}, {"shards", group.size()}};
  std::vector<std::string> pictures;
  const std::string body = base.kind == "frontier" ? merge_frontier_run(out, group, index, merged, opt, commit, pictures)
                                                   : merge_tables(out, group, index, merged, opt, commit, pictures);
  for (const auto& p : pictures) res.pictures.push_back(rel.empty() ? p : rel + "/" + p);

  // machine.json: the first shard's machine, the whole corpus's data, and where each part was made.
  RunManifest mj = base.m;
  mj.data = data;
  mj.skipped = skipped;
  mj.shard = ManifestShard{1, 1, mj.corpus->clips, std::nullopt, group.size()};
  mj.parts.clear();
  double elapsed = 0;
  for (const auto& s : group) {
    const double e = s.m.elapsed_s.value_or(0);
    elapsed += e;
    mj.parts.push_back({s.k, s.n, fs::absolute(s.dir).lexically_normal().string(), s.cpu_name, s.m.date, s.m.command, e,
                        s.m.shard->clips});
  }
  mj.elapsed_s = elapsed;  // the shards' sum: machine time, not the wall time of the job
  mj.merged = ManifestMerge{merged_date, opt.command, group.size()};
  write_file_atomic(out / "summary.md", shards_md(group, mj, opt) + body);
  write_manifest(out, mj);  // last: marks the folder complete
  res.runs.push_back(out);
  res.clips = data.size();
}

}  // namespace

MergeResult merge_shards(const fs::path& out, const std::vector<fs::path>& dirs, const MergeOptions& opt) {
  if (dirs.empty()) throw UsageError("merge needs at least one shard folder");
  std::vector<ShardRun> shards;
  for (const auto& d : dirs) {
    std::error_code ec;
    if (fs::exists(out, ec) && fs::equivalent(out, d, ec))
      throw UsageError("OUT " + out.string() + " is one of the shard folders; merge into a new folder");
    shards.push_back(load_shard(d));
  }
  check_agree(shards);

  // Group by CPU type, in the order first seen.
  std::vector<std::string> keys;
  std::map<std::string, std::vector<ShardRun>> groups;
  for (auto& s : shards) {
    if (!groups.count(s.cpu_key)) keys.push_back(s.cpu_key);
    groups[s.cpu_key].push_back(s);
  }
  for (const auto& k : keys) check_complete(groups[k], groups[k].front().cpu_name);

  MergeResult res;
  res.shards = shards.size();
  res.kind = shards.front().kind;
  if (keys.size() == 1) {
    merge_group(out, groups[keys[0]], opt, res, "");
    return res;
  }
  // Several CPU types: one run each, then the comparison of `compare` across them.
  std::set<std::string> used;
  for (const auto& k : keys) {
    std::string name = slug(groups[k].front().cpu_name);
    for (int i = 2; used.count(name); ++i) name = slug(groups[k].front().cpu_name) + "-" + std::to_string(i);
    used.insert(name);
    merge_group(out / name, groups[k], opt, res, name);
  }
  if (shards.front().kind == "frontier") {
    // `compare` reads tables runs; the frontiers of each CPU type stand side by side.
    std::string md = "# bapbench merge: frontiers of several CPU types\n\n";
    md += fmt::format("`{}` found frontier shards of {} CPU types; each is merged into its own run (decode costs of "
                      "different CPU types never share a table):\n\n",
                      opt.command.empty() ? std::string("bapbench merge") : opt.command, keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i)
      md += fmt::format("- [{}]({}/summary.md): {}, {} shards\n", res.runs[i].filename().string(),
                        res.runs[i].filename().string(), groups[keys[i]].front().cpu_name, groups[keys[i]].size());
    write_file_atomic(out / "summary.md", md);
    return res;
  }
  const Comparison cmp = compare_runs(res.runs);
  cmp.table().write(out / "compare.csv");
  write_file_atomic(out / "compare.json", cmp.json().dump(2) + "\n");
  std::string md = "# bapbench merge: several CPU types\n\n";
  md += fmt::format("`{}` found shards of {} CPU types; each is merged into its own run, then compared by the rules of "
                    "`bapbench compare` (ratio to the first with its 95 % confidence interval from the samples; TSC ticks "
                    "converted to seconds with each run's tsc_hz, never divided across machines):\n\n",
                    opt.command.empty() ? std::string("bapbench merge") : opt.command, keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i)
    md += fmt::format("- [{}]({}/summary.md): {}, {} shards\n", res.runs[i].filename().string(),
                      res.runs[i].filename().string(), groups[keys[i]].front().cpu_name, groups[keys[i]].size());
  md += fmt::format("\n{}\n`compare.csv` and `compare.json` hold every cell.\n", cmp.markdown());
  write_file_atomic(out / "summary.md", md);
  res.compared = true;
  return res;
}

}  // namespace bap::report
