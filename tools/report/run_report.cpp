// run_report.cpp: a run folder's report page, and the pieces the experiment's page shares (run_report.h).
#include "tools/report/run_report.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/io/file_bytes.h"
#include "core/io/json.h"
#include "tools/render/metrics_csv.h"
#include "tools/report/html_text.h"
#include "tools/report/report_page.h"
#include "tools/report/shape_view.h"
#include "tools/report/svg_curves.h"
#include "tools/train/evaluate.h"
#include "tools/train/progress.h"

namespace qloss {

namespace fs = std::filesystem;

bool is_experiment_folder(const std::string& dir) {
  return fs::is_regular_file(fs::path(dir) / "experiment.json") && fs::is_directory(fs::path(dir) / "rows");
}

std::vector<Pick> report_picks(const std::vector<double>& chamfer, int n) {
  std::vector<size_t> order(chamfer.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return chamfer[a] < chamfer[b]; });
  std::vector<Pick> picks;
  auto add = [&](size_t i, const char* why) {
    if (int(picks.size()) >= n) return;
    for (const Pick& p : picks)
      if (p.index == i) return;
    picks.push_back({i, why});
  };
  if (!order.empty()) {
    add(order.front(), "best Chamfer");
    add(order[(order.size() - 1) / 2], "median Chamfer");
    add(order.back(), "worst Chamfer");
  }
  for (size_t i = 0; i < chamfer.size(); ++i) add(i, "first in test.txt");
  return picks;
}

std::string settings_html(const std::string& path) {
  if (!fs::exists(path)) return "";
  const Json config = parse_json(read_file_bytes(path), path);
  std::ostringstream h;
  h << "<h2>Settings</h2>\n<p class=\"note\">" << escape_html(path) << "</p>\n<table>\n";
  for (const auto& [key, value] : config.as_object())
    h << "<tr><th>" << escape_html(key) << "</th><td><code>"
      << escape_html(value.is_string() ? value.as_string() : to_json(value)) << "</code></td></tr>\n";
  h << "</table>\n";
  return h.str();
}

std::string curves_html(const std::string& path) {
  if (!fs::exists(path)) return "";
  const MetricsTable m = read_metrics_csv(path);
  if (m.rows() == 0) return "";
  return "<p class=\"note\">" + escape_html(path) + ": " + std::to_string(m.rows()) +
         " epochs, loss per epoch on a log scale (the train loss is the epoch's mean in training mode; hover a point "
         "for its value)</p>\n" + loss_curves_svg(m);
}

// The per-shape metrics of `t` on the test shapes: from o.eval_csv, RUN/eval_test/eval.csv when it
// lists these shapes, else evaluated here (qloss eval's seeds: each shape's place in the split).
static std::vector<ShapeMetrics> test_metrics(const ReportOptions& o, TrainedModel& t, const std::vector<Sample>& shapes,
                                              std::string& source) {
  const fs::path folder = fs::path(t.checkpoint).parent_path();
  std::string csv = o.eval_csv;
  if (csv.empty() && fs::exists(folder / "eval_test" / "eval.csv")) csv = (folder / "eval_test" / "eval.csv").string();
  if (!csv.empty()) {
    std::vector<ShapeMetrics> rows = parse_evaluation(read_file_bytes(csv), csv);
    bool same = rows.size() == shapes.size();
    for (size_t i = 0; same && i < rows.size(); ++i) same = rows[i].name == shapes[i].name;
    QLOSS_CHECK(same || o.eval_csv.empty(), csv, ": does not list the test split's ", shapes.size(), " shapes in order");
    if (same) {
      source = csv;
      return rows;
    }
  }
  std::vector<ShapeMetrics> rows;
  Progress bar(int64_t(shapes.size()), "shapes");
  EvalOptions options;
  options.sharp_angle_deg = o.sharp_angle;
  for (size_t i = 0; i < shapes.size(); ++i) {
    options.seed = uint64_t(i);
    rows.push_back(evaluate_shape(shapes[i], reconstruct(*t.model, shapes[i].V), options));
    bar.update(int64_t(i + 1), shapes[i].name);
  }
  bar.finish("evaluated " + t.checkpoint);
  source = "evaluated here, as qloss eval does";
  return rows;
}

std::string shape_caption(const Pick& p, const ShapeMetrics& m) {
  char b[200];
  std::snprintf(b, sizeof b, "%s: Chamfer x10^3 %.4g, Metro x10 %.4g, sharp-edge recall at 1%% %s", p.why.c_str(),
                m.chamfer_x1e3, m.metro_x10,
                m.sharp_edges > 0 ? (std::to_string(int(m.edge_recall_1pct * 100 + 0.5)) + "%").c_str() : "n/a");
  return b;
}

ReportPage run_report(const ReportOptions& o) {
  TrainedModel t = load_trained(o.target);
  std::vector<TrainedModel> others;
  for (const std::string& c : o.compare) others.push_back(load_trained(c));
  const std::string data = o.data.empty() ? t.config.data : o.data;
  check_dataset_readable(data, "test");
  const std::vector<Sample> shapes = load_split(data, "test", 0);
  QLOSS_CHECK(!shapes.empty(), data, ": the test split lists no samples");
  std::string eval_source;
  const std::vector<ShapeMetrics> metrics = test_metrics(o, t, shapes, eval_source);
  std::vector<double> chamfer;
  for (const ShapeMetrics& m : metrics) chamfer.push_back(m.chamfer_x1e3);

  const fs::path folder = fs::path(t.checkpoint).parent_path();
  ReportPage page;
  page.title = "qloss report: " + folder.string();
  auto epoch = t.metadata.find("epoch");
  page.subtitle = t.checkpoint + (epoch != t.metadata.end() ? " (epoch " + epoch->second + ")" : "") + ", test split of " +
                  data + " (" + std::to_string(shapes.size()) + " shapes)";
  std::ostringstream body;
  body << settings_html((folder / "config.json").string());
  const std::string curves = curves_html((folder / "metrics.csv").string());
  if (!curves.empty()) body << "<h2>Loss curves</h2>\n" << curves;
  body << "<h2>Evaluation of the test split</h2>\n<p class=\"note\">" << escape_html(eval_source) << "</p>\n"
       << markdown_to_html(evaluation_summary(metrics));
  page.body_html = body.str();

  const std::string label = others.empty() ? "reconstruction" : "reconstruction: " + t.checkpoint;
  for (const Pick& p : report_picks(chamfer, o.shapes)) {
    const Sample& s = shapes[p.index];
    // Made again when test_metrics evaluated here: a few forwards, where keeping every test shape's
    // reconstruction would hold ~170 KB per shape of the split.
    std::vector<LabelledReconstruction> recons{{label, reconstruct(*t.model, s.V)}};
    for (size_t k = 0; k < others.size(); ++k)
      recons.push_back({"reconstruction: " + others[k].checkpoint, reconstruct(*others[k].model, s.V)});
    page.shapes.push_back(shape_view(s, recons, shape_caption(p, metrics[p.index]), o.sharp_angle));
  }
  page.viewers_heading = "Test shapes in 3D";
  char angle[32];
  std::snprintf(angle, sizeof angle, "%g", o.sharp_angle);
  page.viewers_note = std::string("Left: the input, right: a reconstruction (pick either side above it). Sharp edges: the ") +
                      "input mesh's edges with a dihedral angle of at least " + angle + " degrees, boundary and "
                      "non-manifold edges (qloss eval's detector; no annotation is used), sampled every 0.5% of the "
                      "diagonal, green where a reconstruction point is within 1% of the diagonal. Drag to orbit, "
                      "right-drag or shift-drag to pan, wheel or pinch to zoom, double-click to reset.";
  return page;
}

}  // namespace qloss
