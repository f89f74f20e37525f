// experiment_cmd.cpp: `qloss experiment table1` — flags into ExperimentOptions (tools/experiment/experiment.h);
// `qloss experiment summary` — seed folders into SummaryOptions (tools/experiment/summary.h).
#include <cstdio>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "core/parallel.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/experiment/experiment.h"
#include "tools/experiment/summary.h"
#include "tools/prep/prep_pipeline.h"

namespace qloss {

namespace fs = std::filesystem;

static const char* kExperimentUsage =
    "usage: qloss experiment table1 --data DIR[,DIR...] [--test DIR[,DIR...]] --out DIR [--preset lite|paper]\n"
    "                               [--epochs E] [--rows ID,ID...] [--normals uniform|area] [--batch B] [--seed S]\n"
    "                               [--threads T]\n"
    "       qloss experiment table1 --quick --out DIR\n"
    "       qloss experiment summary SEED_DIR [SEED_DIR...] --out DIR";

static const char* kExperimentHelp =
    "Regenerate the paper's Table 1 (Agarwal et al., BMVC 2019): one network per loss, the same data,\n"
    "seed and epochs, compared on the test shapes.\n\n%s\n\n"
    "  --data DIR[,DIR...]  prepared dataset folder(s) (qloss prep); the rows train on their train splits\n"
    "  --test DIR[,DIR...]  test blocks: each folder's test split is its own block of the table (default:\n"
    "                       each --data folder's test split)\n"
    "  --out DIR            the experiment folder (see below); running the same command again continues\n"
    "  --preset P           lite (default) or paper (qloss train --help)\n"
    "  --epochs E           epochs per row (default 40); may grow between runs: rows continue\n"
    "  --rows IDS           the rows to run, comma-separated (default all): normal, surface, quadric,\n"
    "                       chamfer, normal_chamfer, surface_chamfer, quadric_chamfer, and when\n"
    "                       --lr-quadric differs from --lr also quadric-lr<LR>, quadric_chamfer-lr<LR>\n"
    "  --lr LR              Adam's rate of the rows without the quadric loss (default 1e-3, the paper's)\n"
    "  --lr-quadric LR      the rate of the rows with it (default 1e-4, the paper's); the quadric rows are\n"
    "                       repeated at --lr so that both rates are shown\n"
    "  --points N           output points (default: the preset's, 2500)\n"
    "  --normals W          the normal loss's vertex normals: uniform (default: the paper code's, the\n"
    "                       normalised mean of the unit face normals) or area (qloss train's default)\n"
    "  --sharp-angle DEG    dihedral angle from which an input edge is sharp (default 30; qloss eval --help)\n"
    "  --batch B, --seed S  (defaults 16, 1)\n"
    "  --threads T          OpenMP threads (default: all cores); results do not depend on it\n"
    "  --quick              a check in about a minute: 16 generated parts of 400 vertices prepared into\n"
    "                       OUT/data (4 test), 400 output points, 2 epochs, every row\n\n"
    "Each row trains with Adam, batch 16, lr x 0.8 every 100 epochs, as the paper. The point-surface\n"
    "losses (quadric, surface, normal) use the Chamfer correspondence: for each input vertex, its\n"
    "nearest reconstructed point. A two-term row weights Chamfer 1 and the other term by mean Chamfer /\n"
    "mean other term over the train split with the initialised model, so both start equal; the weight\n"
    "and how it was found are in the row's config.json.\n\n"
    "OUT gets experiment.json (settings; a rerun must match them), rows/<id>/ (a qloss train run folder\n"
    "per row: qloss eval, reconstruct and train --resume work on it), rows/<id>/eval_<block>/ (eval.md,\n"
    "eval.csv of the row's final model, and source.json: the checkpoint, test shapes and settings they\n"
    "come from; a rerun reuses them while these are the same and says so), table1.md and table1.csv (the\n"
    "eval.csv values summarised: CD x10^3 and Metro x10, median and max, and sharp-edge / corner recall,\n"
    "per block and row), table1.png (a grid: a column per test shape, 4 of the first block; a row of\n"
    "input meshes, then a row per network: its patch meshes with its CD and Metro on that shape),\n"
    "table1_sharp.png (the same grid without the input row: each input mesh with its sharp-edge samples\n"
    "green where the row's reconstruction comes within 1 %% of the diagonal, red where not). Ctrl-C or a\n"
    "kill stops the running row at a checkpoint; the same command continues it bit-identically and keeps\n"
    "finished rows.\n\n"
    "qloss experiment summary --help: several seeds of table1 in one report.\n";

static const char* kSummaryHelp =
    "Summarise several seeds of one `qloss experiment table1` (the same settings, each its own --seed and\n"
    "--out): the spread over seeds, the paper's numbers beside ours, Quadric + Chamfer against Chamfer\n"
    "shape by shape, and the balance of the two terms of each two-term row.\n\n%s\n\n"
    "  SEED_DIR...  table1 folders (experiment.json, table1.csv, rows/); their experiment.json must agree\n"
    "               but for the seed, and each seed may come once\n"
    "  --out DIR    where summary.md and summary.csv go\n\n"
    "summary.md, for each test block: (1) each table1.csv metric's mean and [min-max] over the seeds that\n"
    "have the row; (2) CD x10^3 and Metro x10 beside the paper's Table 1 (BMVC 2019, ABC test set), rows\n"
    "matched by label and lr; (3) each Quadric + Chamfer row against Chamfer of the same seed on the same\n"
    "shapes (eval.csv): the share of shapes where it is better, the median paired difference with a 95 %%\n"
    "percentile bootstrap interval (10000 resamples, fixed seed) and the exact sign-test p, per seed, whether\n"
    "the sign holds in every seed, and all seeds pooled (labelled: not independent); (4) weighted other term /\n"
    "weighted Chamfer at the first and last epoch (metrics.csv). summary.csv: the same numbers, one a line.\n";

static int summary_command(int argc, char** argv) {
  Args a(argc, argv, 3);
  if (a.help()) {
    std::printf(kSummaryHelp, kExperimentUsage);
    return 0;
  }
  SummaryOptions o;
  o.out = a.text("out", "");
  a.finish();
  o.seeds = a.positional();
  if (o.seeds.empty()) throw UsageError("summary: give the seed folders (each made by qloss experiment table1 --seed S)");
  if (o.out.empty()) throw UsageError("summary: --out DIR is required (where summary.md and summary.csv go)");
  o.command = "qloss";
  for (int i = 1; i < argc; ++i) o.command += std::string(" ") + argv[i];
  run_summary(o);
  return 0;
}

static int experiment_command(int argc, char** argv) {
  if (argc > 2 && std::string(argv[2]) == "summary") return summary_command(argc, argv);
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kExperimentHelp, kExperimentUsage);
    return 0;
  }
  ExperimentOptions o;
  const bool quick = a.flag("quick");
  const std::string data = a.text("data", ""), tests = a.text("test", ""), rows = a.text("rows", "");
  o.out = a.text("out", "");
  o.preset = a.text("preset", "lite");
  if (o.preset != "lite" && o.preset != "paper") throw UsageError("--preset must be lite or paper, got '" + o.preset + "'");
  o.epochs = a.integer("epochs", quick ? 2 : 40, 1, 1000000);
  o.batch = a.integer("batch", 16, 2, 100000);
  o.seed = a.integer("seed", 1, 0, std::numeric_limits<int64_t>::max());
  o.lr = a.real("lr", 1e-3, 1e-12, 10.0);
  o.lr_quadric = a.real("lr-quadric", 1e-4, 1e-12, 10.0);
  o.points = a.integer("points", quick ? 400 : 0, 0, 1 << 22);
  o.threads = a.integer("threads", num_threads(), 1, 1024);
  o.normals = a.text("normals", "uniform");
  if (o.normals != "uniform" && o.normals != "area") throw UsageError("--normals must be uniform or area, got '" + o.normals + "'");
  o.sharp_angle = a.real("sharp-angle", 30.0, 1e-3, 180.0);
  o.stop_after_steps = a.integer("stop-after-steps", 0, 0, std::numeric_limits<int64_t>::max());  // testing
  a.finish();
  const std::vector<std::string> words = a.positional();
  if (words.empty() || words[0] != "table1")
    throw UsageError(words.empty() ? "which experiment? (table1, summary)"
                                   : "unknown experiment '" + words[0] + "' (table1, summary)");
  if (words.size() > 1) throw UsageError("unexpected argument '" + words[1] + "'");
  if (o.out.empty()) throw UsageError("--out DIR is required (the experiment folder)");
  if (quick && !data.empty()) throw UsageError("--quick makes its own data: give --data or --quick, not both");
  if (!quick && data.empty()) throw UsageError("--data DIR is required (a folder made by qloss prep), or --quick");
  if (!rows.empty()) o.rows = comma_list(rows, "rows");
  if (!tests.empty()) o.tests = comma_list(tests, "test");
  o.command = "qloss";
  for (int i = 1; i < argc; ++i) o.command += std::string(" ") + argv[i];
  select_rows(o);  // an unknown row is reported before any work
  set_num_threads(int(o.threads));
  if (quick) {
    const std::string dir = (fs::path(o.out) / "data").string();
    PrepOptions p;
    p.vertices = 400;
    p.test_fraction = 0.25;
    p.seed = uint64_t(o.seed);
    p.metro_samples = 200;
    p.progress = false;
    const PrepResult r = prepare_synthetic(16, dir, p);
    if (prep_exit_code(r) != 0) throw Error("--quick: preparing " + dir + " failed");
    o.data = {dir};
  } else {
    o.data = comma_list(data, "data");
  }
  return run_table1(o);
}

const Command kExperimentCommand{"experiment", kExperimentUsage,
                                 "the paper's experiments: table1 trains one network per loss and tabulates them; "
                                 "summary joins seeds",
                                 experiment_command};

}  // namespace qloss
