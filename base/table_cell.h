#pragma once
// One cell of a results table, as the study's rows hand them to the reports: codecs/ produces them
// (Table 2's settings, the figures' data), reports/ writes them, and neither includes the other.
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace bap {

struct TableCell {
  struct Real {
    double value;
    int precision;  // fixed digits, trailing zeros trimmed (reports/csv.h)
  };
  // empty (an absent value, never a made-up 0), a boolean, an integer, a real, or text
  std::variant<std::monostate, bool, long long, Real, std::string> value;

  static TableCell empty() { return {}; }
  static TableCell boolean(bool v) { return {v}; }
  static TableCell integer(long long v) { return {v}; }
  static TableCell real(double v, int precision = 6) { return {Real{v, precision}}; }
  static TableCell real(std::optional<double> v, int precision = 6) { return v ? real(*v, precision) : empty(); }
  static TableCell text(std::string v) { return {std::move(v)}; }
};

struct NamedCell {
  std::string name;
  TableCell cell;
};

// A block of rows of one figure's CSV (Figs. 4–6: fig4_<motion>.csv, ...). A file's blocks come from
// one or more study rows; `order` places them, then the order they were given.
struct FigureRows {
  std::string file;  // its name, {motion} standing for the clip's motion: "fig4_{motion}_level.csv"
  int order = 0;
  std::vector<std::string> header;
  std::vector<std::vector<TableCell>> rows;
};

}  // namespace bap
