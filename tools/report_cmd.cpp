// report_cmd.cpp: `qloss report` — a run or an experiment as one self-contained HTML page
// (tools/report/run_report.h).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/parallel.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/report/run_report.h"

namespace qloss {

namespace fs = std::filesystem;

static const char* kReportUsage =
    "usage: qloss report RUN_DIR|EXPERIMENT_DIR [--out FILE.html] [--shapes N] [--data DIR] [--eval EVAL_CSV]\n"
    "                    [--compare RUN[,RUN...]] [--sharp-angle DEG] [--threads T]";

static const char* kReportHelp =
    "Write one HTML page to open in any current browser, offline: its CSS and JavaScript inline (plain\n"
    "WebGL, nothing fetched), the geometry embedded (16-bit quantised coordinates, base64).\n\n%s\n\n"
    "  RUN_DIR         a run folder of qloss train, or a model folder (qloss export): its settings\n"
    "                  (config.json), its loss curves (metrics.csv, log scale, hover for the values), the\n"
    "                  evaluation of the test split (median / max / mean, as eval.md) and a 3D viewer per\n"
    "                  shown test shape: the input mesh, its vertices, its sharp edges green where\n"
    "                  recalled at 1%% of the diagonal and red where missed, the reconstructed points and\n"
    "                  the AtlasNet patch meshes (a colour per patch), each a toggle; input and\n"
    "                  reconstruction side by side with linked cameras\n"
    "  EXPERIMENT_DIR  a folder of qloss experiment table1: the table as table1.md, each row's curves,\n"
    "                  and per shown shape of the first test block a viewer whose two sides each show the\n"
    "                  input or any row's reconstruction\n"
    "  --out FILE      the page (default: DIR/report.html)\n"
    "  --shapes N      test shapes shown, 0 to 8 (default 6): the best, the median and the worst by\n"
    "                  Chamfer (an experiment: its first row's), then the first ones of test.txt; each\n"
    "                  has two WebGL canvases, and browsers keep at most 16 alive on one page\n"
    "  --data DIR      the dataset whose test split is shown (default: the run's own; an experiment: its\n"
    "                  first test block)\n"
    "  --eval FILE     a run: the eval.csv of this model on that test split (default RUN_DIR/eval_test/\n"
    "                  eval.csv when it lists the split, else the shapes are evaluated here as qloss eval)\n"
    "  --compare RUNS  a run: further runs or model folders (comma-separated) whose reconstructions of the\n"
    "                  same shapes can be picked on either side of each viewer\n"
    "  --sharp-angle DEG  the dihedral angle from which an input edge is sharp (default 30, as qloss eval)\n"
    "  --threads T     threads for the reconstructions and an evaluation done here\n\n"
    "The sharp edges are qloss eval's detector's (dihedral angle, boundary and non-manifold edges, sampled\n"
    "every 0.5%% of the diagonal), not an ABC annotation; the page says so.\n\n"
    "Opened as FILE.html#selftest, the page checks itself: it draws each layer, toggle and view, reads\n"
    "its canvases back and writes what it drew into <pre id=\"qloss-selftest\"> (tests/tools/\n"
    "test_report.cpp opens it so in headless Chromium).\n";

static int report_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kReportHelp, kReportUsage);
    return 0;
  }
  ReportOptions o;
  std::string out = a.text("out", "");
  o.shapes = int(a.integer("shapes", o.shapes, 0, 8));  // two WebGL canvases each: browsers keep 16 per page
  o.data = a.text("data", "");
  o.eval_csv = a.text("eval", "");
  const std::string compare = a.text("compare", "");
  if (!compare.empty()) o.compare = comma_list(compare, "compare");
  o.sharp_angle = a.real("sharp-angle", o.sharp_angle, 0.01, 180.0);
  set_num_threads(int(a.integer("threads", num_threads(), 1, 1024)));
  a.finish();
  if (a.positional().size() != 1) throw UsageError("give one run, model or experiment folder");
  o.target = a.positional()[0];
  const bool experiment = is_experiment_folder(o.target);
  if (experiment && (!o.eval_csv.empty() || !o.compare.empty()))
    throw UsageError("--eval and --compare are for a run folder, not an experiment folder");
  if (out.empty()) {
    const fs::path dir = fs::is_directory(o.target) ? fs::path(o.target) : fs::path(o.target).parent_path();
    out = (dir / "report.html").string();
  }
  const std::string html = report_html(experiment ? experiment_report(o) : run_report(o));
  write_file_atomically(out, html);
  std::printf("%s\n", out.c_str());
  return 0;
}

const Command kReportCommand{"report", kReportUsage, "a run or an experiment as one HTML page with 3D viewers",
                             report_command};

}  // namespace qloss
