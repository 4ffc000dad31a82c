#include "reports/csv.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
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

CsvReader::CsvReader(const std::filesystem::path& path) : file_(path.string()) {
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) throw IoError(file_, std::string("cannot open: ") + std::strerror(errno));
  buf_.resize(1 << 16);
}

CsvReader::CsvReader(std::string_view text, std::string file) : file_(std::move(file)), view_(text) {}

CsvReader::~CsvReader() {
  if (f_) std::fclose(f_);
}

bool CsvReader::refill() {
  if (!f_) return false;
  const std::size_t n = std::fread(buf_.data(), 1, buf_.size(), f_);
  if (n == 0) {
    if (std::ferror(f_)) throw IoError(file_, "read failed");
    return false;
  }
  view_ = std::string_view(buf_.data(), n);
  pos_ = 0;
  return true;
}

int CsvReader::get() {
  if (pos_ == view_.size() && !refill()) return EOF;
  return static_cast<unsigned char>(view_[pos_++]);
}

int CsvReader::peek() {
  if (pos_ == view_.size() && !refill()) return EOF;
  return static_cast<unsigned char>(view_[pos_]);
}

// RFC 4180: quoted fields (a doubled quote inside), CRLF or LF between records.
bool CsvReader::next(std::vector<std::string>& row) {
  row.clear();
  std::string field;
  bool quoted = false, field_started = false;
  for (int c = get(); c != EOF; c = get()) {
    if (quoted) {
      if (c == '"') {
        if (peek() == '"') {
          field += '"';
          get();
        } else {
          quoted = false;
        }
      } else {
        if (c == '\n') ++line_;
        field += static_cast<char>(c);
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
      if (c == '\r' && peek() == '\n') get();
      row.push_back(std::move(field));
      ++line_;
      ++records_;
      return true;
    } else {
      field += static_cast<char>(c);
      field_started = true;
    }
  }
  if (quoted) throw InputError::at_line(file_, line_, "unterminated quoted field");
  if (field_started || !row.empty()) {
    row.push_back(std::move(field));
    ++records_;
    return true;
  }
  return false;
}

namespace {
// The header, then each row checked against it: fn(row, its 0-based index).
void read_records(CsvReader& r, std::vector<std::string>& header,
                  const std::function<void(std::vector<std::string>&, std::size_t)>& fn) {
  std::vector<std::string> row;
  if (!r.next(header)) throw InputError::whole_file(r.file(), "empty CSV (no header row)");
  for (std::size_t i = 0; r.next(row); ++i) {
    if (row.size() != header.size())
      throw InputError::at_line(r.file(), i + 2, fmt::format("row has {} fields, the header has {}", row.size(), header.size()));
    fn(row, i);
  }
}
}  // namespace

CsvTable parse_csv(const std::string& text, const std::string& file) {
  CsvReader r(text, file);
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header;
  read_records(r, header, [&](std::vector<std::string>& row, std::size_t) { rows.push_back(std::move(row)); });
  CsvTable t(std::move(header));
  t.set_source(file);
  for (auto& row : rows) {
    for (auto& c : row) t.cell(std::move(c));
    t.end_row();
  }
  return t;
}

CsvTable read_csv(const std::filesystem::path& path) {
  return parse_csv(read_text_file(path, std::size_t{1} << 28), path.string());
}

std::vector<std::string> for_each_csv_batch(const std::filesystem::path& path, std::size_t batch,
                                            const std::function<void(const CsvTable&, std::size_t)>& fn) {
  CsvReader r(path);
  std::optional<CsvTable> t;
  std::vector<std::string> header;
  std::size_t first = 0;
  auto flush = [&] {
    if (t && !t->rows().empty()) fn(*t, first);
    t.reset();
  };
  read_records(r, header, [&](std::vector<std::string>& row, std::size_t i) {
    if (!t) {
      t.emplace(header);
      t->set_source(path.string());
      first = i;
    }
    for (auto& c : row) t->cell(std::move(c));
    t->end_row();
    if (t->rows().size() >= batch) flush();
  });
  flush();
  return header;
}

std::vector<std::string> read_csv_header(const std::filesystem::path& path) {
  CsvReader r(path);
  std::vector<std::string> header;
  if (!r.next(header)) throw InputError::whole_file(path.string(), "empty CSV (no header row)");
  return header;
}

const std::string& CsvRow::text(const char* col) const { return t.at(row, col); }

std::optional<double> CsvRow::maybe(const char* col) const {
  const std::string& s = text(col);
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v))
    throw InputError::at_line(file.string(), first_row + row + 2, fmt::format("{} '{}' is not a number", col, s));
  return v;
}

double CsvRow::number(const char* col) const {
  const auto v = maybe(col);
  if (!v) throw InputError::at_line(file.string(), first_row + row + 2, fmt::format("{} is empty, not a number", col));
  return *v;
}

std::size_t CsvRow::count(const char* col) const {
  const double v = number(col);
  if (v < 0 || v != std::floor(v))
    throw InputError::at_line(file.string(), first_row + row + 2, fmt::format("{} '{}' is not a count", col, text(col)));
  return static_cast<std::size_t>(v);
}

bool CsvRow::flag(const char* col) const {
  const std::string& s = text(col);
  if (s != "true" && s != "false" && s != "1" && s != "0")
    throw InputError::at_line(file.string(), first_row + row + 2, fmt::format("{} '{}' is not true or false", col, s));
  return s == "true" || s == "1";
}

}  // namespace bap::report
