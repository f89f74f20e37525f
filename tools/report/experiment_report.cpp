// experiment_report.cpp: an experiment folder's report page, a viewer switching between the table's rows (run_report.h).
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/io/file_bytes.h"
#include "core/io/json.h"
#include "tools/report/html_text.h"
#include "tools/report/report_page.h"
#include "tools/report/run_report.h"
#include "tools/report/shape_view.h"
#include "tools/train/evaluate.h"

namespace qloss {

namespace fs = std::filesystem;

namespace {

struct TableRow {
  std::string id, label;
};

// The first test block's name and its rows, in table1.csv's order (block,row,label,...: the
// experiment writes no comma into a row id or label).
std::vector<TableRow> first_block_rows(const fs::path& dir, std::string& block) {
  const std::string path = (dir / "table1.csv").string();
  std::istringstream in(read_file_bytes(path));
  std::string line;
  std::getline(in, line);  // the header
  std::vector<TableRow> rows;
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::string b, id, label;
    std::getline(cells, b, ',');
    std::getline(cells, id, ',');
    std::getline(cells, label, ',');
    if (block.empty()) block = b;
    if (b == block) rows.push_back({id, label});
  }
  QLOSS_CHECK(!rows.empty(), path, ": no rows (has the experiment finished its evaluation?)");
  return rows;
}

// The first test block's folder: --data, else experiment.json's first "tests" entry (or "data"),
// as given to the experiment (relative to where it ran) or relative to the experiment's folder.
std::string first_block_folder(const fs::path& dir, const std::string& data) {
  if (!data.empty()) return data;
  const Json settings = parse_json(read_file_bytes((dir / "experiment.json").string()), (dir / "experiment.json").string());
  const Json* tests = settings.find("tests");
  if (!tests || tests->as_array().empty()) tests = &settings.at("data");
  const std::string first = tests->as_array().at(0).as_string();
  if (fs::exists(fs::path(first) / "test.txt") || fs::path(first).is_absolute()) return first;
  return (dir / first).string();
}

}  // namespace

ReportPage experiment_report(const ReportOptions& o) {
  const fs::path dir(o.target);
  std::string block;
  const std::vector<TableRow> rows = first_block_rows(dir, block);
  const std::string data = first_block_folder(dir, o.data);
  check_dataset_readable(data, "test");
  const std::vector<Sample> shapes = load_split(data, "test", 0);
  QLOSS_CHECK(!shapes.empty(), data, ": the test split lists no samples");

  const std::string first_eval = (dir / "rows" / rows[0].id / ("eval_" + block) / "eval.csv").string();
  const std::vector<ShapeMetrics> metrics = parse_evaluation(read_file_bytes(first_eval), first_eval);
  QLOSS_CHECK(metrics.size() == shapes.size(), first_eval, ": ", metrics.size(), " shapes, but ", data, "'s test split has ",
              shapes.size());
  std::vector<double> chamfer;
  for (size_t i = 0; i < metrics.size(); ++i) {
    QLOSS_CHECK(metrics[i].name == shapes[i].name, first_eval, ": shape ", i + 1, " is ", metrics[i].name, ", not ",
                shapes[i].name, " (is ", data, " the experiment's first test block?)");
    chamfer.push_back(metrics[i].chamfer_x1e3);
  }

  ReportPage page;
  page.kind = "experiment";
  page.title = "qloss report: " + dir.string();
  page.subtitle = "qloss experiment table1, " + std::to_string(rows.size()) + " rows; viewers: test block " + block + " (" +
                  data + ", " + std::to_string(shapes.size()) + " shapes)";
  std::ostringstream body;
  const fs::path table = dir / "table1.md";
  if (fs::exists(table)) body << markdown_to_html(read_file_bytes(table.string()));  // its own title is its first heading
  body << "<h2>Loss curves of the rows</h2>\n";
  for (const TableRow& r : rows)
    body << "<details><summary>" << escape_html(r.label) << "</summary>\n"
         << curves_html((dir / "rows" / r.id / "metrics.csv").string()) << "</details>\n";
  page.body_html = body.str();

  std::vector<TrainedModel> models;
  for (const TableRow& r : rows) models.push_back(load_trained((dir / "rows" / r.id).string()));
  for (const Pick& p : report_picks(chamfer, o.shapes)) {
    const Sample& s = shapes[p.index];
    std::vector<LabelledReconstruction> recons;
    for (size_t k = 0; k < rows.size(); ++k) recons.push_back({rows[k].label, reconstruct(*models[k].model, s.V)});
    page.shapes.push_back(shape_view(s, recons, shape_caption(p, metrics[p.index]) + " (row " + rows[0].label + ")",
                                     o.sharp_angle));
  }
  page.viewers_heading = "Test shapes in 3D, every row";
  page.viewers_note =
      "Shapes picked by the first row's Chamfer distance. Above each view, pick the input or any row's "
      "reconstruction: two rows side by side, or the input beside one. Sharp edges as qloss eval detects them "
      "(dihedral angle, boundary and non-manifold edges), green where the row shown (on the input's side: the row "
      "on the right) comes within 1% of the diagonal. Drag to orbit, right-drag or shift-drag to pan, wheel or "
      "pinch to zoom, double-click to reset.";
  return page;
}

}  // namespace qloss
