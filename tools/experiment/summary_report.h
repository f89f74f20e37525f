// summary_report.h: the report `qloss experiment summary` builds, shared by its two files —
// summary.cpp (the frame, sections 1 and 2) and summary_paired.cpp (sections 3 and 4). Not an API.
#pragma once
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "losses/combined.h"
#include "tools/experiment/summary.h"
#include "tools/experiment/summary_data.h"

namespace qloss {

struct Row {  // a row of any seed's table1.csv, in order of first appearance
  std::string id, label;
  double lr;
  LossWeights weights;
};

struct Report {
  const SummaryOptions& o;
  std::vector<SeedFolder> seeds;
  std::vector<std::string> blocks;  // in order of first appearance
  std::vector<Row> rows;
  std::ostringstream md;
  std::string csv;

  void csv_line(const std::vector<std::string>& cells);  // quoted where a cell holds a comma or a quote
  // The seeds that have (block, row), with their table1.csv line, in seed-folder order.
  std::vector<std::pair<const SeedFolder*, const TableLine*>> lines_of(const std::string& block, const std::string& row) const;
};

// table1.md's numbers: 3 significant digits, "—" for NaN.
std::string cell(double x, const char* format = "%.3g");
std::string csv_number(double x);  // %.6g, "nan"

struct Spread {  // of the values that are not NaN
  int64_t n = 0;
  double mean = std::nan(""), min = std::nan(""), max = std::nan("");
};
Spread spread(const std::vector<double>& v);  // the mean summed in order
std::string spread_cell(const Spread& s);     // "mean [min–max]", the value alone when n = 1, "—" when 0

std::string summary_explanation(const SummaryOptions& o);  // the paragraphs under the command line
void paired_section(Report& r);   // 3
void balance_section(Report& r);  // 4

}  // namespace qloss
