// report_page.h: the one self-contained HTML file `qloss report` writes.
//
// <head>: the title, report.css inline, and a first script that collects every JavaScript error
// (window.onerror, unhandled rejections, console.error) into <pre id="qloss-errors">. <body>: the
// title and subtitle, the sections' HTML as given (settings, curves, tables: already escaped by
// their makers), an empty <div id="viewers"> that viewer.js fills with one section per shape, the
// self-test's <pre id="qloss-selftest"> (filled when the page is opened as report.html#selftest),
// the data as <script type="application/json" id="qloss-data"> ({"kind", "grids": [triangles,
// ...], "shapes": [shape_view, ...]}, each reconstruction's "F" an index into "grids", where every
// distinct patch triangulation is once; written by json_for_script) and viewer.js inline.
// report.css and viewer.js are files of this folder, embedded at build time (CMakeLists.txt:
// report_assets.h). Nothing is fetched: the page works offline.
#pragma once
#include <string>
#include <vector>

#include "core/io/json.h"

namespace qloss {

struct ReportPage {
  std::string title;             // text (escaped here)
  std::string subtitle;          // text (escaped here)
  std::string body_html;         // the sections before the viewers, markup as is
  std::string viewers_heading;   // text of the <h2> above the viewers (escaped here)
  std::string viewers_note;      // text under it (escaped here)
  std::string kind = "run";      // "run" or "experiment"
  std::vector<Json> shapes;      // shape_view.h values
};

std::string report_html(const ReportPage& page);

}  // namespace qloss
