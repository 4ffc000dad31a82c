// bapbench report: the page. One file: the data as JSON, the plotting JS and the CSS inline, and a
// Content-Security-Policy that forbids every fetch, so the page makes no network request even if a
// later edit tried to.
#include <string>

#include "report_page_assets.h"  // generated from reports/report_page.{js,css} (cmake/embed_text.cmake)
#include "reports/report.h"

namespace bap::report {
namespace {

// JSON inside <script>: '<' only occurs inside JSON strings, where \u003c means the same, and no
// "</script>" or "<!--" can end or confuse the element.
std::string script_safe(const std::string& json_text) {
  std::string out;
  out.reserve(json_text.size() + json_text.size() / 50);
  for (char c : json_text) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

}  // namespace

std::string report_html(const nlohmann::json& data) {
  std::string page;
  page += "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += "<meta name=\"generator\" content=\"bapbench report\">\n";
  page += "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline'; "
          "style-src 'unsafe-inline'; img-src data:\">\n";
  page += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  page += "<title>bapbench report</title>\n<style>\n";
  page += kReportPageCss;
  page += "</style>\n</head>\n<body>\n";
  page += "<noscript>This report draws its tables and charts with the JavaScript inside this file; "
          "the data is in the script element below.</noscript>\n";
  page += "<script type=\"application/json\" id=\"bap-data\">";
  page += script_safe(data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  page += "</script>\n<script>\n";
  page += kReportPageJs;
  page += "</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace bap::report
