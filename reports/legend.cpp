#include "reports/legend.h"

#include "energy/measurement.h"

namespace bap::report {

std::string ProvenanceLegend::code(const std::string& text) {
  if (text.empty()) return text;
  if (auto it = code_of_.find(text); it != code_of_.end()) return it->second;
  const std::string base = provenance_code(text);
  std::string c = base;
  for (int k = 2; text_of_.count(c); ++k) c = base + "~" + std::to_string(k);
  text_of_[c] = text;
  code_of_[text] = c;
  return c;
}

void ProvenanceLegend::shorten(CsvTable& t) {
  const auto& h = t.header();
  for (std::size_t col = 0; col < h.size(); ++col) {
    if (h[col].size() < 7 || h[col].compare(h[col].size() - 7, 7, "_source") != 0) continue;
    for (std::size_t r = 0; r < t.rows().size(); ++r) t.set(r, col, code(t.rows()[r][col]));
  }
}

CsvTable ProvenanceLegend::table() const {
  CsvTable t({"code", "kind", "text"});
  for (const auto& [c, text] : text_of_) t.cell(c).cell(c.substr(0, c.find(':'))).cell(text).end_row();
  return t;
}

}  // namespace bap::report
