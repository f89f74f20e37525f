// test_op_table.cpp: core/README.md's derivatives table has a row for every op of the one op list
// (core/op_list.h) — the op name is the row's first word — and each row names its gradcheck.
// (That every op also has a gradcheck row is checked by each layer's table: test_gradcheck.cpp,
// tests/nn/test_gradcheck_nn.cpp, tests/losses/test_losses.cpp.)
#include <doctest/doctest.h>

#include <cctype>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/op_list.h"

namespace qloss::test {

// The first-cell op name -> the row's cells, for each row of the "## Derivatives table" section.
static std::map<std::string, std::vector<std::string>> derivatives_rows(const std::string& readme) {
  std::map<std::string, std::vector<std::string>> rows;
  std::istringstream in(readme);
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) inside = line == "## Derivatives table";
    if (!inside || line.rfind("| ", 0) != 0) continue;
    std::vector<std::string> cells;
    std::string cell;
    for (size_t i = 1; i < line.size(); ++i) {
      if (line[i] == '|' && line[i - 1] != '\\') {
        cells.push_back(cell);
        cell.clear();
      } else {
        cell += line[i];
      }
    }
    if (cells.empty()) continue;
    size_t b = cells[0].find_first_not_of(' '), e = b;
    while (e < cells[0].size() && (std::isalnum(static_cast<unsigned char>(cells[0][e])) || cells[0][e] == '_')) ++e;
    if (b != std::string::npos && e > b) rows[cells[0].substr(b, e - b)] = cells;
  }
  return rows;
}

static std::string read_readme() {
  std::ifstream f(std::string(QLOSS_SOURCE_DIR) + "/core/README.md");
  REQUIRE_MESSAGE(f.good(), "cannot read core/README.md under ", QLOSS_SOURCE_DIR);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST_CASE("op table: core/README.md's derivatives table has a row per op, naming its gradcheck") {
  const auto rows = derivatives_rows(read_readme());
  REQUIRE(rows.size() >= 10);  // the parser found the table
  for (int i = 0; i < kOpCount; ++i) {
    const std::string name = op_name(Op(i));
    const auto it = rows.find(name);
    CHECK_MESSAGE(it != rows.end(), "core/README.md's derivatives table has no row for op '", name, "'");
    if (it == rows.end()) continue;
    const std::vector<std::string>& cells = it->second;
    const bool names_a_check = cells.size() >= 4 && cells[3].find_first_not_of(' ') != std::string::npos;
    CHECK_MESSAGE(names_a_check, "the row of op '", name, "' names no gradcheck");
  }
}

TEST_CASE("op table: the README parser finds a row and misses a dropped one") {
  const std::string text =
      "## Derivatives table\n| op | forward | gradient | gradcheck |\n|---|---|---|---|\n"
      "| add | y = a + b | ∂a = g | add |\n| edge_conv (nn/) | h | ∂ \\| x | test_fused |\n## Next\n| mul | a | b | c |\n";
  const auto rows = derivatives_rows(text);
  CHECK(rows.count("add") == 1);
  CHECK(rows.count("edge_conv") == 1);
  CHECK(rows.at("edge_conv").size() == 4);
  CHECK(rows.count("mul") == 0);  // outside the section
  CHECK(rows.count("op") == 1);   // the header row parses too; no op is called "op"
}

}  // namespace qloss::test
