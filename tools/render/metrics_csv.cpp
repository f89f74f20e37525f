// metrics_csv.cpp: split metrics.csv into named columns of numbers (metrics_csv.h).
#include "tools/render/metrics_csv.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.h"
#include "core/io/file_bytes.h"
#include "geometry/text_cursor.h"  // parse_double

namespace qloss {

const std::vector<double>* MetricsTable::column(std::string_view name) const {
  for (size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) return &values[c];
  return nullptr;
}

static std::vector<std::string_view> split_cells(std::string_view line) {
  std::vector<std::string_view> cells;
  for (size_t start = 0;;) {
    const size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

MetricsTable parse_metrics_csv(std::string_view text, const std::string& what) {
  MetricsTable t;
  int64_t line_no = 0;
  for (size_t pos = 0; pos < text.size();) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::vector<std::string_view> cells = split_cells(line);
    if (line_no == 1) {
      QLOSS_CHECK(cells[0] == "epoch", what,
                  ":1: expected a header starting with 'epoch' (as qloss train writes), found '", line, "'");
      std::set<std::string_view> seen;
      for (std::string_view name : cells) {
        QLOSS_CHECK(!name.empty() && seen.insert(name).second, what,
                    ":1: expected distinct non-empty column names, found '", name, "' in '", line, "'");
        t.columns.emplace_back(name);
      }
      t.values.resize(cells.size());
      continue;
    }
    if (line.empty() && pos >= text.size()) break;  // the final line break
    QLOSS_CHECK(cells.size() == t.columns.size(), what, ":", line_no, ": expected ", t.columns.size(),
                " comma-separated cells as in the header, found ", cells.size());
    for (size_t c = 0; c < cells.size(); ++c) {
      double x = std::nan("");
      QLOSS_CHECK(cells[c].empty() || parse_double(cells[c], x), what, ":", line_no, ": column '", t.columns[c],
                  "': expected a number or nothing, found '", cells[c], "'");
      QLOSS_CHECK(c > 0 || std::isfinite(x), what, ":", line_no, ": expected an epoch number, found '", cells[c], "'");
      t.values[c].push_back(x);
    }
  }
  QLOSS_CHECK(line_no > 0, what, ": empty, expected a header line starting with 'epoch'");
  return t;
}

MetricsTable read_metrics_csv(const std::string& path) { return parse_metrics_csv(read_file_bytes(path), path); }

}  // namespace qloss
