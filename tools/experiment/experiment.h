// experiment.h: `qloss experiment table1` — the paper's Table 1 as one resumable command.
//
// The paper (Agarwal, Yoon, Gopi, BMVC 2019, Table 1) trains one network per loss — Normal,
// Surface, Quadric, Chamfer, Normal + Chamfer, Surface + Chamfer, Quadric + Chamfer — on the same
// data, seed and epochs, and compares their reconstructions of the test shapes by Chamfer distance
// ×10³ and Metro error ×10 (median and max). This file holds the rows, the driver and the table.
//
// OUT/experiment.json   the settings (a rerun must give the same ones, except --epochs, --rows, --threads)
// OUT/rows/<id>/        one ordinary `qloss train` run folder per row (config.json, metrics.csv,
//                       last.safetensors, ...), so a row can be evaluated, reconstructed or resumed alone
// OUT/rows/<id>/eval_<block>/  eval.csv and eval.md of the row's final model on each test block, and
//                       source.json: what they were computed from (eval_record.h), so that a rerun
//                       reuses them while the checkpoint, the test shapes and the settings are the same
// OUT/table1.md, table1.csv    the table
// OUT/table1.png        a grid (tools/render/figure_grid.h): a column per figure shape (4 test shapes
//                       spread over the first block), a row for the input meshes, then a row per table
//                       row: its reconstruction as AtlasNet patch meshes, captioned with its CD x10^3 and
//                       Metro x10 on that shape; one scale per column. 2330 pixels wide, 420 per row
// OUT/table1_sharp.png  the same columns, a row per table row: the input mesh with its sharp-edge
//                       samples, green where the row's reconstruction comes within 1 % of the diagonal,
//                       red where not, captioned with the green share
//
// The normal loss uses the paper code's vertex normals (normalised mean of the unit face normals,
// geometry/normals.h NormalWeighting::Uniform) unless --normals area.
//
// Two-term rows are weighted so that both terms contribute equally at the start: the Chamfer weight
// is 1 and the other term's weight is (mean Chamfer) / (mean other term), both means taken over the
// train split with the initialised model before any update (tools/train/train_data.h initial_loss_terms).
// The weight, rounded to the 6 significant digits config.json keeps, and how it was found are in the
// row's config.json ("loss", "calibration").
//
// Killing the command and running it again continues: finished rows are kept, an interrupted row
// resumes bit-identically (qloss train --resume), a row whose checkpoint changed is evaluated again
// (the others' evaluations are reused, one line each says so), and the table and figures are redone:
// the table from the eval.csv files as written, so a rerun gives the same table.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "losses/combined.h"

namespace qloss {

struct ExperimentRow {
  std::string id;     // folder name under OUT/rows/, e.g. "quadric_chamfer"
  std::string label;  // as in the paper's table, e.g. "Quadric + Chamfer"
  LossWeights weights;  // the terms (1 each); a two-term row is calibrated before training
  double lr = 1e-3;
};

struct ExperimentOptions {
  std::vector<std::string> data;   // training folders (train splits together)
  std::vector<std::string> tests;  // test blocks: each folder's test split (default: each data folder's)
  std::string out;
  std::string preset = "lite";
  std::string normals = "uniform"; // the normal loss's vertex normals: uniform (the paper code's) or area
  int64_t epochs = 40, batch = 16, seed = 1, threads = 1, points = 0;  // points 0: the preset's
  double lr = 1e-3, lr_quadric = 1e-4;
  std::vector<std::string> rows;   // row ids to run (empty: table1_rows' defaults)
  double sharp_angle = 30.0;
  int64_t stop_after_steps = 0;    // testing: stop the running row as if Ctrl-C came after this many steps
  std::string command;             // the command line, written into table1.md
};

// The paper's seven rows (Normal ... Quadric + Chamfer) with the paper's learning rates: lr, and
// lr_quadric for the rows with the quadric loss. When lr_quadric != lr, two more rows repeat the
// quadric rows at lr ("quadric-lr<lr>", "quadric_chamfer-lr<lr>"), so both rates are shown.
std::vector<ExperimentRow> table1_rows(double lr, double lr_quadric);

// The rows o.rows names (all of table1_rows when empty), in that order; UsageError for an unknown
// or repeated id.
std::vector<ExperimentRow> select_rows(const ExperimentOptions& o);

// Trains what is missing, evaluates every row on every block (or reuses the evaluation), writes the
// table and the figures.
// Returns 0, or 130 when a row was interrupted (its checkpoint is saved; run again to continue).
int run_table1(const ExperimentOptions& o);

}  // namespace qloss
