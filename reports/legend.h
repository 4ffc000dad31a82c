#pragma once
// Provenance cells as short codes ("measured:tsc", "modeled:wnic:eq10") with one legend file
// (provenance.csv: code,kind,text) holding each code's full text.
#include <map>
#include <string>

#include "reports/csv.h"

namespace bap::report {

class ProvenanceLegend {
 public:
  // Replaces every cell of each *_source column by its code, remembering the full text. Two texts
  // with one code get "~2", "~3", ... so a code always names one text.
  void shorten(CsvTable& t);
  std::string code(const std::string& text);
  CsvTable table() const;  // code,kind,text, sorted by code
  bool empty() const { return text_of_.empty(); }

 private:
  std::map<std::string, std::string> text_of_;  // code → text
  std::map<std::string, std::string> code_of_;  // text → code
};

}  // namespace bap::report
