// run_report.h: what `qloss report` puts on its page, for a run folder and for an experiment folder.
//
// A run folder (qloss train's, or a model folder of qloss export): the settings (its config.json),
// the loss curves (metrics.csv, svg_curves.h), the test split's evaluation summary (eval.md's
// table, evaluate.h's evaluation_summary) from an eval.csv — --eval FILE, else RUN/eval_test/eval.csv
// when it lists exactly the test split, else evaluated here as qloss eval does — and a viewer
// (shape_view.h) for N test shapes: the best, the median and the worst by Chamfer, then the first
// ones of test.txt. `compare` adds other runs' or models' reconstructions of the same shapes,
// to put side by side.
// An experiment folder (qloss experiment table1's: experiment.json, rows/<id>/, table1.md): the
// table as table1.md has it, each row's loss curves, and for N shapes of the first test block
// (picked as above by the first row's Chamfer, from rows/<id>/eval_<block>/eval.csv) a viewer
// with one reconstruction per row.
#pragma once
#include <string>
#include <vector>

#include "tools/report/report_page.h"

namespace qloss {

struct ReportOptions {
  std::string target;                // run, model or experiment folder (or a checkpoint file)
  std::string data;                  // the test shapes' dataset folder; empty: the run's own (experiment: its first test block)
  std::string eval_csv;              // run: an eval.csv of this model on that data's test split
  std::vector<std::string> compare;  // run: further runs or models to reconstruct the same shapes with
  int shapes = 6;                    // viewers (qloss report allows 8: two WebGL contexts each, 16 per page)
  double sharp_angle = 30.0;         // as qloss eval --sharp-angle
};

// True when dir is an experiment folder (experiment.json and rows/ in it).
bool is_experiment_folder(const std::string& dir);

// The page (report_page.h's report_html makes its HTML).
ReportPage run_report(const ReportOptions& o);
ReportPage experiment_report(const ReportOptions& o);

// The shapes a report shows, given each shape's Chamfer distance: the best, the median (the lower
// middle one of an even count), the worst, then the first ones in order, n in all (at most all),
// each with why it was picked ("best Chamfer", ...). Ties go to the lower index.
struct Pick {
  size_t index;
  std::string why;
};
std::vector<Pick> report_picks(const std::vector<double>& chamfer, int n);
struct ShapeMetrics;
// A viewer's caption: why the shape was picked, its Chamfer, Metro and sharp-edge recall.
std::string shape_caption(const Pick& p, const ShapeMetrics& m);

// Pieces both pages use: a folder's config.json as a settings table, and a metrics.csv as a
// section with its SVG curves (empty when the file is missing).
std::string settings_html(const std::string& config_json_path);
std::string curves_html(const std::string& metrics_csv_path);

}  // namespace qloss
