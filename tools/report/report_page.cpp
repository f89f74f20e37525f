// report_page.cpp: assembles the report's HTML around the embedded CSS and viewer (report_page.h).
#include "tools/report/report_page.h"

#include <algorithm>
#include <sstream>

#include "tools/report/html_text.h"
#include "tools/report/report_assets.h"  // generated: kReportCss, kViewerJs

namespace qloss {

// Runs before anything else on the page, so that no error goes unseen (the browser test reads it).
static const char* kErrorCapture = R"(<script>
window.qlossErrors = [];
window.qlossError = function (message) {
  window.qlossErrors.push(String(message));
  var e = document.getElementById('qloss-errors');
  if (e) e.textContent = window.qlossErrors.join('\n');
};
window.addEventListener('error', function (e) { window.qlossError('error: ' + e.message + ' (' + e.filename + ':' + e.lineno + ')'); });
window.addEventListener('unhandledrejection', function (e) { window.qlossError('unhandled rejection: ' + e.reason); });
(function () {
  var original = console.error;
  console.error = function () { window.qlossError('console.error: ' + Array.prototype.join.call(arguments, ' ')); original.apply(console, arguments); };
})();
</script>
)";

// A copy of object `o` with member `key` replaced by `value`.
static Json with_member(const Json& o, const std::string& key, Json value) {
  Json out = Json::object();
  for (const auto& [k, v] : o.as_object()) out.set(k, k == key ? value : v);
  return out;
}

// The data viewer.js reads: the shapes, each reconstruction's patch triangles ("F") replaced by an
// index into "grids". A model triangulates the same uv grid for every shape, so each grid is
// written once instead of once per shape and row.
static Json page_data(const ReportPage& page) {
  Json grids = Json::array(), shapes = Json::array();
  std::vector<std::string> seen;  // each grid's base64, in "grids" order
  for (const Json& shape : page.shapes) {
    Json recons = Json::array();
    for (const Json& r : shape.at("recons").as_array()) {
      const std::string& q = r.at("F").at("q").as_string();
      size_t g = std::find(seen.begin(), seen.end(), q) - seen.begin();
      if (g == seen.size()) {
        seen.push_back(q);
        grids.push_back(r.at("F"));
      }
      recons.push_back(with_member(r, "F", Json::integer(int64_t(g))));
    }
    shapes.push_back(with_member(shape, "recons", std::move(recons)));
  }
  Json data = Json::object();
  data.set("kind", Json::string(page.kind));
  data.set("grids", std::move(grids));
  data.set("shapes", std::move(shapes));
  return data;
}

std::string report_html(const ReportPage& page) {
  const Json data = page_data(page);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>" << escape_html(page.title) << "</title>\n"
    << kErrorCapture << "<style>\n" << kReportCss << "</style>\n</head>\n<body>\n"
    << "<pre id=\"qloss-errors\" class=\"errors\"></pre>\n"
    << "<h1>" << escape_html(page.title) << "</h1>\n<p class=\"sub\">" << escape_html(page.subtitle) << "</p>\n"
    << page.body_html;
  if (!page.shapes.empty())
    h << "<h2>" << escape_html(page.viewers_heading) << "</h2>\n<p class=\"note\">" << escape_html(page.viewers_note)
      << "</p>\n";
  h << "<div id=\"viewers\"></div>\n<pre id=\"qloss-selftest\" class=\"selftest\"></pre>\n"
    << "<script type=\"application/json\" id=\"qloss-data\">" << json_for_script(to_json(data)) << "</script>\n"
    << "<script>\n" << kViewerJs << "</script>\n</body>\n</html>\n";
  return h.str();
}

}  // namespace qloss
