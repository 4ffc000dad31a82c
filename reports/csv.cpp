#include "reports/csv.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "base/atomic_file.h"
#include "base/error.h"

namespace bap::report {

std::string format_number(double v, int precision) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  std::string s = fmt::format("{:.{}f}", v, precision);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string csv_escape(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

CsvTable& CsvTable::cell(std::string v) {
  pending_.push_back(std::move(v));
  return *this;
}
CsvTable& CsvTable::cell(double v, int precision) { return cell(format_number(v, precision)); }
CsvTable& CsvTable::cell(std::optional<double> v, int precision) {
  return cell(v ? format_number(*v, precision) : std::string());
}
CsvTable& CsvTable::cell_int(long long v) { return cell(std::to_string(v)); }

void CsvTable::end_row() {
  if (pending_.size() != header_.size())
    throw std::logic_error(fmt::format("CSV row has {} cells, header has {}", pending_.size(), header_.size()));
  rows_.push_back(std::move(pending_));
  pending_.clear();
}

std::string CsvTable::to_string() const {
  std::string out;
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i) out += ',';
      out += csv_escape(cells[i]);
    }
    out += "\r\n";  // RFC 4180 line break
  };
  line(header_);
  for (const auto& r : rows_) line(r);
  return out;
}

void CsvTable::write(const std::filesystem::path& path) const { write_file_atomic(path, to_string()); }

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  if (!source_.empty()) throw InputError::at_line(source_, 1, "no column '" + name + "' in the header");
  throw std::out_of_range("no CSV column '" + name + "'");
}

CsvTable parse_csv(const std::string& text, const std::string& file) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, field_started = false;
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"' && !field_started) {
      quoted = field_started = true;
    } else if (c == ',') {
      row.push_back(std::move(field));
      field.clear();
      field_started = false;
    } else if (c == '\r' || c == '\n') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      row.push_back(std::move(field));
      field.clear();
      field_started = false;
      rows.push_back(std::move(row));
      row.clear();
      ++line;
    } else {
      field += c;
      field_started = true;
    }
  }
  if (quoted) throw InputError::at_line(file, line, "unterminated quoted field");
  if (field_started || !row.empty()) {
    row.push_back(std::move(field));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError::whole_file(file, "empty CSV (no header row)");
  CsvTable t(rows.front());
  t.set_source(file);
  for (std::size_t r = 1; r < rows.size(); ++r) {
    if (rows[r].size() != t.header().size())
      throw InputError::at_line(file, r + 1,
                                fmt::format("row has {} fields, the header has {}", rows[r].size(), t.header().size()));
    for (auto& c : rows[r]) t.cell(std::move(c));
    t.end_row();
  }
  return t;
}

CsvTable read_csv(const std::filesystem::path& path) {
  return parse_csv(read_text_file(path, std::size_t{1} << 28), path.string());
}

const std::string& CsvRow::text(const char* col) const { return t.at(row, col); }

std::optional<double> CsvRow::maybe(const char* col) const {
  const std::string& s = text(col);
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v))
    throw InputError::at_line(file.string(), row + 2, fmt::format("{} '{}' is not a number", col, s));
  return v;
}

double CsvRow::number(const char* col) const {
  const auto v = maybe(col);
  if (!v) throw InputError::at_line(file.string(), row + 2, fmt::format("{} is empty, not a number", col));
  return *v;
}

std::size_t CsvRow::count(const char* col) const {
  const double v = number(col);
  if (v < 0 || v != std::floor(v))
    throw InputError::at_line(file.string(), row + 2, fmt::format("{} '{}' is not a count", col, text(col)));
  return static_cast<std::size_t>(v);
}

bool CsvRow::flag(const char* col) const {
  const std::string& s = text(col);
  if (s != "true" && s != "false" && s != "1" && s != "0")
    throw InputError::at_line(file.string(), row + 2, fmt::format("{} '{}' is not true or false", col, s));
  return s == "true" || s == "1";
}

}  // namespace bap::report
