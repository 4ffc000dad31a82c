// FrontierWriter: frontier.csv, frontier.json and frontier_equal_error.csv streamed a clip at a time to
// temporaries in the folder, fsync'ed and renamed at finish() (base/atomic_file.h's rule, without
// holding the files in memory).
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "base/atomic_file.h"
#include "base/error.h"
#include "reports/frontier.h"

namespace bap::report {
namespace fs = std::filesystem;

namespace {

std::string_view without_header(const std::string& csv, const std::string& header_line, const fs::path& file) {
  const auto nl = csv.find('\n');
  const std::string_view head(csv.data(), nl == std::string::npos ? csv.size() : nl + 1);
  if (head != header_line)  // a bug: the batches disagree on the bandwidths
    throw std::logic_error("FrontierWriter: a batch's header differs from the first's (" + file.string() + ")");
  return std::string_view(csv).substr(head.size());
}

std::string first_line(const std::string& csv) {
  const auto nl = csv.find('\n');
  return nl == std::string::npos ? csv : csv.substr(0, nl + 1);
}

}  // namespace

struct FrontierWriter::Impl {
  fs::path dir;
  StreamedFile csv, cells_csv, json, cells_json;
  std::string csv_header, cells_header;
  bool any_points = false, any_cells = false, finished = false;
  explicit Impl(const fs::path& d)
      : dir(d), csv(d / "frontier.csv"), cells_csv(d / "frontier_equal_error.csv"), json(d / "frontier.json"),
        cells_json(d / "frontier.json.cells") {}
};

FrontierWriter::FrontierWriter(const fs::path& dir) : impl_(std::make_unique<Impl>(dir)) {
  impl_->json.write("{\n \"points\": [");
}

FrontierWriter::~FrontierWriter() = default;

void FrontierWriter::add(const std::vector<FrontierPoint>& points, const std::vector<EqualErrorCell>& cells) {
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("FrontierWriter::add after finish");
  if (points.empty() && cells.empty()) return;
  const FrontierTexts t = frontier_texts(points, cells);
  if (!points.empty()) {
    if (m.csv_header.empty()) {
      m.csv_header = first_line(t.csv);
      m.csv.write(t.csv);
    } else {
      m.csv.write(without_header(t.csv, m.csv_header, m.dir / "frontier.csv"));
    }
  }
  if (m.cells_header.empty()) {
    m.cells_header = first_line(t.equal_error_csv);
    m.cells_csv.write(t.equal_error_csv);
  } else {
    m.cells_csv.write(without_header(t.equal_error_csv, m.cells_header, m.dir / "frontier_equal_error.csv"));
  }
  for (const auto& row : t.point_json) {
    m.json.write(m.any_points ? ",\n  " : "\n  ");
    m.json.write(row);
    m.any_points = true;
  }
  for (const auto& row : t.cell_json) {
    m.cells_json.write(m.any_cells ? ",\n  " : "\n  ");
    m.cells_json.write(row);
    m.any_cells = true;
  }
}

void FrontierWriter::finish(const std::string& meta_json_text) {
  Impl& m = *impl_;
  if (m.finished) return;
  const nlohmann::json meta = nlohmann::json::parse(meta_json_text);  // before anything is renamed
  if (m.csv_header.empty()) m.csv.write(frontier_texts({}, {}).csv);  // the header alone
  if (m.cells_header.empty()) m.cells_csv.write(frontier_texts({}, {}).equal_error_csv);
  m.json.write(m.any_points ? "\n ],\n \"equal_max_error\": [" : "],\n \"equal_max_error\": [");
  m.json.append(m.cells_json);
  m.json.write(m.any_cells ? "\n ],\n \"meta\": " : "],\n \"meta\": ");
  m.json.write(meta.dump(1));
  m.json.write("\n}\n");
  m.csv.commit();
  m.cells_csv.commit();
  m.json.commit();
  m.finished = true;
}

}  // namespace bap::report
