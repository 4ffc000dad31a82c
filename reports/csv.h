#pragma once
// RFC 4180 CSV tables: a header row, then rows of cells; written atomically.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bap::report {

class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header) : header_(std::move(header)) {}

  // A row is built cell by cell in header order; end_row() checks the count.
  CsvTable& cell(std::string v);
  CsvTable& cell(double v, int precision = 6);            // fixed, trailing zeros trimmed
  CsvTable& cell(std::optional<double> v, int precision = 6);  // empty when absent (never a made-up 0)
  CsvTable& cell_int(long long v);
  CsvTable& cell_bool(bool v) { return cell(std::string(v ? "true" : "false")); }
  void end_row();
  // Rewrites one cell of a finished row (e.g. a provenance text into its code).
  void set(std::size_t row, std::size_t col, std::string v) { rows_.at(row).at(col) = std::move(v); }

  const std::vector<std::string>& header() const { return header_; }
  const std::vector<std::vector<std::string>>& rows() const { return rows_; }
  std::string to_string() const;
  void write(const std::filesystem::path& path) const;  // atomic

  // Column index by name. A table read from a file throws InputError (file:1: no column 'x'),
  // one built in memory std::out_of_range (a bug, not bad input).
  std::size_t column(const std::string& name) const;
  // The file a parsed table came from (empty for tables built in memory).
  const std::string& source() const { return source_; }
  void set_source(std::string file) { source_ = std::move(file); }
  const std::string& at(std::size_t row, const std::string& col) const { return rows_.at(row).at(column(col)); }

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::string> pending_;
  std::string source_;
};

std::string format_number(double v, int precision = 6);
std::string csv_escape(const std::string& s);

// Parses RFC 4180 text (quoted fields, doubled quotes, CRLF or LF). Throws InputError naming `file`.
CsvTable parse_csv(const std::string& text, const std::string& file);
CsvTable read_csv(const std::filesystem::path& path);

// The same records read one at a time, from a file (streamed, not read whole) or from text: for
// tables too large to hold. InputError naming the file (unterminated quote, empty file).
class CsvReader {
 public:
  explicit CsvReader(const std::filesystem::path& path);
  CsvReader(std::string_view text, std::string file);
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;
  bool next(std::vector<std::string>& record);  // false at the end
  std::size_t records() const { return records_; }  // read so far, the header included
  const std::string& file() const { return file_; }

 private:
  int get();
  int peek();
  bool refill();
  std::string file_;
  std::FILE* f_ = nullptr;
  std::string buf_;
  std::string_view view_;
  std::size_t pos_ = 0, line_ = 1, records_ = 0;
};

// A file's header and rows, `batch` rows at a time: fn(rows, first_row), each batch a table with the
// file's header and source (so column and CsvRow errors name the file). The header alone: no call.
// InputError as read_csv's.
std::vector<std::string> for_each_csv_batch(const std::filesystem::path& path, std::size_t batch,
                                            const std::function<void(const CsvTable&, std::size_t)>& fn);
// The header row of a file, reading no further.
std::vector<std::string> read_csv_header(const std::filesystem::path& path);

// Typed cells of one row of a read table; each InputError names the file, the line and the column.
struct CsvRow {
  const CsvTable& t;
  const std::filesystem::path& file;
  std::size_t row = 0;
  std::size_t first_row = 0;  // the table's first row in its file (a batch of for_each_csv_batch)
  const std::string& text(const char* col) const;  // InputError: no such column
  std::optional<double> maybe(const char* col) const;  // empty: nullopt
  double number(const char* col) const;
  std::size_t count(const char* col) const;
  bool flag(const char* col) const;  // true/false or 1/0
};

}  // namespace bap::report
