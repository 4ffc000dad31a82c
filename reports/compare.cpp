#include "reports/compare.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "codecs/common/atomic_file.h"
#include "codecs/common/error.h"

namespace bap::report {
namespace fs = std::filesystem;

namespace {

struct Run {
  fs::path dir;
  nlohmann::json machine;
  std::string cpu;
  std::vector<std::string> folders;
  std::vector<CsvTable> table2;
};

Run load_run(const fs::path& dir) {
  Run r;
  r.dir = dir;
  const fs::path mj = dir / "machine.json";
  if (!fs::exists(mj)) throw UsageError(dir.string() + " is not a `bapbench tables` folder (no machine.json)");
  try {
    r.machine = nlohmann::json::parse(read_text_file(mj, 1 << 24));
  } catch (const nlohmann::json::exception& e) {
    throw InputError::whole_file(mj.string(), std::string("not valid JSON: ") + e.what());
  }
  // A file of the right syntax but the wrong shape is bad input too, not an internal error.
  const auto& j = r.machine;
  auto bad_shape = [&](const std::string& what) { throw InputError::whole_file(mj.string(), what); };
  if (!j.is_object()) bad_shape("is not a JSON object");
  if (!j.contains("machine") || !j["machine"].is_object() || !j["machine"].contains("cpu") ||
      !j["machine"]["cpu"].is_object())
    bad_shape("has no machine.cpu object");
  if (!j.contains("folders") || !j["folders"].is_array()) bad_shape("has no folders array");
  for (const auto& f : j["folders"])
    if (!f.is_string()) bad_shape("folders holds a non-string entry");
  if (!j.contains("data") || !j["data"].is_array()) bad_shape("has no data array");
  if (!j.contains("git_commit") || !j["git_commit"].is_string()) bad_shape("has no git_commit string");
  if (j["machine"]["cpu"].contains("model_name") && !j["machine"]["cpu"]["model_name"].is_string())
    bad_shape("machine.cpu.model_name is not a string");
  const auto& cpu = r.machine["machine"]["cpu"];
  r.cpu = cpu.value("model_name", std::string("unknown CPU"));
  for (const auto& f : r.machine.value("folders", nlohmann::json::array())) {
    r.folders.push_back(f.get<std::string>());
    r.table2.push_back(read_csv(dir / f.get<std::string>() / "table2.csv"));
  }
  if (r.folders.empty()) throw InputError::whole_file(mj.string(), "lists no result folders");
  return r;
}

const char* kCodecs[] = {"mpeg4", "bai8", "bai_packed", "bai_closed"};
const char* kQcpColumns[] = {"bai8_fdf", "bai8_nd", "bai_packed_fdf", "bai_packed_nd", "bai_packed_bits",
                             "bai_closed_fdf", "bai_closed_nd"};

std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  try {
    return std::stod(s);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Ratios only between figures of one kind: both measured core cycles, or both TSC reference cycles.
std::string kind_of(const std::string& source) {
  if (source.rfind("measured:perf:", 0) == 0) return "perf";
  if (source.rfind("measured:tsc", 0) == 0) return "tsc";
  if (source.rfind("measured:", 0) == 0) return source.substr(0, source.find(' '));
  if (source.rfind("modeled:", 0) == 0) return "modeled";
  return "unavailable";
}

}  // namespace

CsvTable compare_runs(const std::vector<fs::path>& dirs) {
  if (dirs.size() < 2) throw UsageError("compare needs at least two run folders");
  std::vector<Run> runs;
  for (const auto& d : dirs) runs.push_back(load_run(d));
  const Run& base = runs.front();
  for (std::size_t i = 1; i < runs.size(); ++i) {
    const Run& r = runs[i];
    if (r.machine["data"] != base.machine["data"])
      throw UsageError(fmt::format("{} and {} were made on different data (clips or their hashes differ)",
                                   base.dir.string(), r.dir.string()));
    if (r.machine.value("git_commit", "") != base.machine.value("git_commit", ""))
      throw UsageError(fmt::format("{} is commit {}, {} is commit {}: compare runs of one commit",
                                   base.dir.string(), base.machine.value("git_commit", "?"), r.dir.string(),
                                   r.machine.value("git_commit", "?")));
    if (r.folders != base.folders)
      throw UsageError(fmt::format("{} and {} hold different frame-rate folders", base.dir.string(), r.dir.string()));
    for (std::size_t f = 0; f < base.folders.size(); ++f) {
      const CsvTable& a = base.table2[f];
      const CsvTable& b = r.table2[f];
      if (a.rows().size() != b.rows().size())
        throw UsageError(fmt::format("{}/{} and {}/{} hold different motions", base.dir.string(), base.folders[f],
                                     r.dir.string(), r.folders[f]));
      for (std::size_t row = 0; row < a.rows().size(); ++row) {
        if (a.at(row, "motion") != b.at(row, "motion") || a.at(row, "frames") != b.at(row, "frames"))
          throw UsageError(fmt::format("{}: row {} is {} in one run and {} in the other", base.folders[f], row + 1,
                                       a.at(row, "motion"), b.at(row, "motion")));
        for (const char* q : kQcpColumns)
          if (a.at(row, q) != b.at(row, q))
            throw UsageError(fmt::format("{} {}: different QCPs ({} = {} in {}, {} in {})", base.folders[f],
                                         a.at(row, "motion"), q, a.at(row, q), base.dir.string(), b.at(row, q),
                                         r.dir.string()));
      }
    }
  }

  CsvTable out({"folder", "motion", "codec", "run", "run_dir", "cpu", "decode_cycles_per_frame", "decode_cycles_source",
                "decode_cycles_ratio_to_first", "decode_energy_uJ_per_frame", "decode_energy_source",
                "decode_energy_ratio_to_first", "decode_ns_per_frame", "decode_ns_ratio_to_first"});
  for (std::size_t f = 0; f < base.folders.size(); ++f)
    for (std::size_t row = 0; row < base.table2[f].rows().size(); ++row)
      for (const char* codec : kCodecs) {
        const std::string p = std::string(codec) + "_decode_";
        const CsvTable& t0 = base.table2[f];
        auto c0 = number(t0.at(row, p + "cycles_per_frame"));
        auto e0 = number(t0.at(row, p + "energy_uJ_per_frame"));
        auto n0 = number(t0.at(row, p + "ns_per_frame"));
        const std::string ck0 = kind_of(t0.at(row, p + "cycles_source"));
        const std::string ek0 = kind_of(t0.at(row, p + "energy_source"));
        for (std::size_t i = 0; i < runs.size(); ++i) {
          const CsvTable& t = runs[i].table2[f];
          auto c = number(t.at(row, p + "cycles_per_frame"));
          auto e = number(t.at(row, p + "energy_uJ_per_frame"));
          auto n = number(t.at(row, p + "ns_per_frame"));
          auto ratio = [](std::optional<double> a, std::optional<double> b, bool same_kind) -> std::optional<double> {
            if (!a || !b || *b == 0 || !same_kind) return std::nullopt;
            return *a / *b;
          };
          out.cell(base.folders[f]).cell(t0.at(row, "motion")).cell(codec).cell_int(static_cast<long long>(i + 1));
          out.cell(runs[i].dir.string()).cell(runs[i].cpu);
          out.cell(c, 1).cell(t.at(row, p + "cycles_source"))
              .cell(ratio(c, c0, kind_of(t.at(row, p + "cycles_source")) == ck0), 6);
          out.cell(e, 4).cell(t.at(row, p + "energy_source"))
              .cell(ratio(e, e0, kind_of(t.at(row, p + "energy_source")) == ek0), 6);
          out.cell(n, 1).cell(ratio(n, n0, true), 6);
          out.end_row();
        }
      }
  return out;
}

std::string compare_text(const CsvTable& t) {
  std::string o = fmt::format("{:<8} {:<14} {:<11} {:>3} {:<28} {:>14} {:>8} {:>12} {:>8}\n", "folder", "motion",
                              "codec", "run", "cpu", "cycles/frame", "ratio", "ns/frame", "ratio");
  for (std::size_t r = 0; r < t.rows().size(); ++r) {
    auto v = [&](const char* c) { return t.at(r, c).empty() ? std::string("n/a") : t.at(r, c); };
    o += fmt::format("{:<8} {:<14} {:<11} {:>3} {:<28} {:>14} {:>8} {:>12} {:>8}\n", t.at(r, "folder"),
                     t.at(r, "motion"), t.at(r, "codec"), t.at(r, "run"), t.at(r, "cpu").substr(0, 28),
                     v("decode_cycles_per_frame"), v("decode_cycles_ratio_to_first"), v("decode_ns_per_frame"),
                     v("decode_ns_ratio_to_first"));
  }
  return o;
}

}  // namespace bap::report
