// summary_data.h: what `qloss experiment summary` reads of the folders `qloss experiment table1`
// writes (experiment.h): one folder per seed.
//
// SEED_DIR/experiment.json            the settings; every folder must hold the same but for "seed"
// SEED_DIR/table1.csv                 block,row,label,lr,loss,epochs,train_seconds, then the metric
//                                     columns (cd_x1e3_median, ...), one line per block and row
// SEED_DIR/rows/<row>/metrics.csv     per epoch: the unweighted mean of each term (tools/train/trainer.cpp)
// SEED_DIR/rows/<row>/eval_<block>/eval.csv  one line per test shape: shape, then its metrics
//                                     (tools/train/evaluate.h); "nan" where a shape has no value
// A missing or malformed file is an Error naming the file (and the line); folders that do not hold
// the same experiment are a UsageError.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/json.h"
#include "losses/combined.h"

namespace qloss {

struct TableLine {
  std::string block, row, label;  // table1.csv's block, row id and the paper's label
  double lr = 0;
  LossWeights weights;            // the loss column
  int64_t epochs = 0;
  std::vector<double> values;     // one per SeedFolder::metrics; NaN for "nan"
};

struct SeedFolder {
  std::string dir;
  int64_t seed = 0;
  Json settings;                     // experiment.json
  std::vector<std::string> metrics;  // table1.csv's metric columns, in file order
  std::vector<TableLine> lines;      // in file order

  const TableLine* find(const std::string& block, const std::string& row) const;  // nullptr when absent
};

SeedFolder read_seed_folder(const std::string& dir);

// UsageError unless the folders hold one experiment (experiment.json the same but for "seed",
// table1.csv's columns the same), each with its own seed.
void check_seed_folders(const std::vector<SeedFolder>& seeds);

struct EvalTable {
  std::string path;
  std::vector<std::string> shapes;          // in file order, each once
  std::vector<std::string> columns;         // the header after "shape"
  std::vector<std::vector<double>> values;  // values[column][shape]

  const std::vector<double>& column(const std::string& name) const;  // Error naming the file when absent
};

EvalTable read_eval_csv(const std::string& path);

// The cells of one CSV line: commas separate, a cell in double quotes may hold commas ("" is a quote).
std::vector<std::string> csv_cells(std::string_view line);

}  // namespace qloss
