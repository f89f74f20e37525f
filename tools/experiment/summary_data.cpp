// summary_data.cpp: reading seed folders, their table1.csv and eval.csv, and checking they match (summary_data.h).
#include "tools/experiment/summary_data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/error.h"
#include "core/io/file_bytes.h"
#include "geometry/text_cursor.h"  // parse_double, parse_int64
#include "tools/train/train_config.h"  // parse_loss_weights

namespace qloss {

namespace fs = std::filesystem;

namespace {

// The lines of a text file without their line breaks; a final empty line is dropped.
std::vector<std::string_view> text_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  for (size_t pos = 0; pos < text.size();) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    pos = end + 1;
  }
  return lines;
}

// A number, "nan", or an empty cell (NaN: a value not measured).
double number_cell(const std::string& cell, const std::string& where, const std::string& column) {
  double x = std::nan("");
  if (cell.empty()) return x;
  QLOSS_CHECK(parse_double(cell, x), where, ": column '", column, "': expected a number or nan, found '", cell, "'");
  return x;
}

const char* const kTableKeys[] = {"block", "row", "label", "lr", "loss", "epochs", "train_seconds"};
constexpr size_t kTableKeyCount = sizeof kTableKeys / sizeof kTableKeys[0];

void read_table1(const std::string& path, SeedFolder& f) {
  const std::string text = read_file_bytes(path);
  const std::vector<std::string_view> lines = text_lines(text);
  const std::vector<std::string> header = csv_cells(lines[0]);
  QLOSS_CHECK(header.size() > kTableKeyCount && std::equal(kTableKeys, kTableKeys + kTableKeyCount, header.begin()),
              path, ":1: expected a header 'block,row,label,lr,loss,epochs,train_seconds,<metrics>...' as qloss "
              "experiment table1 writes, found '", lines[0], "'");
  f.metrics.assign(header.begin() + kTableKeyCount, header.end());
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::string where = path + ":" + std::to_string(i + 1);
    const std::vector<std::string> cells = csv_cells(lines[i]);
    QLOSS_CHECK(cells.size() == header.size(), where, ": expected ", header.size(), " cells as in the header, found ",
                cells.size());
    TableLine t{cells[0], cells[1], cells[2], number_cell(cells[3], where, "lr"), {}, 0, {}};
    try {
      t.weights = parse_loss_weights(cells[4]);
    } catch (const std::exception& e) {
      fail(where, ": column 'loss': ", e.what());
    }
    QLOSS_CHECK(parse_int64(cells[5], t.epochs), where, ": column 'epochs': expected a whole number, found '", cells[5], "'");
    for (size_t c = kTableKeyCount; c < cells.size(); ++c) t.values.push_back(number_cell(cells[c], where, header[c]));
    QLOSS_CHECK(!f.find(t.block, t.row), where, ": block '", t.block, "' row '", t.row, "' appears twice");
    f.lines.push_back(std::move(t));
  }
}

}  // namespace

std::vector<std::string> csv_cells(std::string_view line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      cells.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

const TableLine* SeedFolder::find(const std::string& block, const std::string& row) const {
  for (const TableLine& t : lines)
    if (t.block == block && t.row == row) return &t;
  return nullptr;
}

SeedFolder read_seed_folder(const std::string& dir) {
  SeedFolder f;
  f.dir = dir;
  const fs::path settings = fs::path(dir) / "experiment.json", table = fs::path(dir) / "table1.csv";
  for (const fs::path& p : {settings, table})
    if (!fs::is_regular_file(p))
      throw UsageError(dir + " is not a finished qloss experiment table1 folder: no " + p.string());
  f.settings = parse_json(read_file_bytes(settings.string()), settings.string());
  QLOSS_CHECK(f.settings.is_object(), settings.string(), ": expected a JSON object");
  f.seed = f.settings.at("seed").as_int64();
  read_table1(table.string(), f);
  return f;
}

void check_seed_folders(const std::vector<SeedFolder>& seeds) {
  const SeedFolder& first = seeds.at(0);
  const std::string first_json = first.dir + "/experiment.json";
  for (size_t i = 1; i < seeds.size(); ++i) {
    const SeedFolder& f = seeds[i];
    for (size_t j = 0; j < i; ++j)
      if (seeds[j].seed == f.seed)
        throw UsageError(seeds[j].dir + " and " + f.dir + " both hold seed " + std::to_string(f.seed) +
                         ": give each seed's folder once");
    // Every key of either file but "seed", compared as JSON text.
    std::set<std::string> keys;
    for (const SeedFolder* s : {&first, &f})
      for (const auto& [key, value] : s->settings.as_object()) keys.insert(key);
    for (const std::string& key : keys) {
      if (key == "seed") continue;
      const Json* a = first.settings.find(key);
      const Json* b = f.settings.find(key);
      const std::string ta = a ? to_json(*a) : "(absent)", tb = b ? to_json(*b) : "(absent)";
      if (ta != tb)
        throw UsageError(first.dir + " and " + f.dir + " are not one experiment: \"" + key + "\" is " + ta + " in " +
                         first_json + " but " + tb + " in " + f.dir + "/experiment.json (only the seed may differ)");
    }
    if (f.metrics != first.metrics)
      throw UsageError(first.dir + " and " + f.dir + ": table1.csv's metric columns differ (written by other qloss versions?)");
  }
}

const std::vector<double>& EvalTable::column(const std::string& name) const {
  for (size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) return values[c];
  fail(path, ": no column '", name, "' in the header");
}

EvalTable read_eval_csv(const std::string& path) {
  EvalTable t;
  t.path = path;
  const std::string text = read_file_bytes(path);
  const std::vector<std::string_view> lines = text_lines(text);
  std::vector<std::string> header = csv_cells(lines[0]);
  QLOSS_CHECK(header.size() > 1 && header[0] == "shape", path, ":1: expected a header 'shape,<metrics>...' as qloss eval "
              "writes, found '", lines[0], "'");
  t.columns.assign(header.begin() + 1, header.end());
  t.values.resize(t.columns.size());
  std::set<std::string> seen;
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::string where = path + ":" + std::to_string(i + 1);
    const std::vector<std::string> cells = csv_cells(lines[i]);
    QLOSS_CHECK(cells.size() == header.size(), where, ": expected ", header.size(), " cells as in the header, found ",
                cells.size());
    QLOSS_CHECK(seen.insert(cells[0]).second, where, ": shape '", cells[0], "' appears twice");
    t.shapes.push_back(cells[0]);
    for (size_t c = 1; c < cells.size(); ++c) t.values[c - 1].push_back(number_cell(cells[c], where, header[c]));
  }
  return t;
}

}  // namespace qloss
