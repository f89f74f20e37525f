// summary.h: `qloss experiment summary` — several seeds of `qloss experiment table1` in one report:
// the spread over seeds, the paper's numbers beside ours, Quadric + Chamfer against Chamfer shape by
// shape, and the balance of the two weighted terms of each two-term row.
//
// Input: SEED_DIR... (summary_data.h), one experiment run with different --seed. Output:
// OUT/summary.md   the command line, what each section means, then
//   1. seeds   per block and row, each table1.csv metric: mean over the seeds that have the row, [min–max]
//   2. paper   CD ×10³ and Metro ×10 (median, max) beside the paper's Table 1 (paper_table1.h), by label
//   3. paired  each Quadric + Chamfer row (chamfer and quadric weights only, any lr) against Chamfer
//              (chamfer alone), same seed, shapes joined by name, on chamfer_x1e3, metro_x10,
//              edge_recall_1pct and corner_recall_1pct of eval.csv (paired_stats.h), per seed and
//              block; whether the median difference has one sign in every seed; all seeds' pairs
//              pooled (labelled: the same shapes once per seed, not independent)
//   4. balance each two-term row: weight_other · other / (weight_chamfer · chamfer) from metrics.csv's
//              unweighted term means, train (and test) columns, at the first and the last epoch
// OUT/summary.csv  the same numbers, one per line:
//   section,block,row,seed,metric,n,value,low,high,better,worse,ties,p
//   seeds:   seed "all"; n seeds with a value; value the mean, low / high the min / max
//   paper:   block and seed empty; row the paper's row as our row id; value the paper's
//   paired:  row the Q+C row; seed S or "pooled"; metric the eval.csv column; n shapes; value the
//            median of Q+C − C, low / high its 95 % bootstrap interval; better / worse / ties of Q+C; p
//   balance: block empty; metric train_ratio_epoch_E or test_ratio_epoch_E; value the ratio
// Cells that do not apply are empty; NaN is "nan".
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace qloss {

struct SummaryOptions {
  std::vector<std::string> seeds;  // the seed folders, at least one
  std::string out;
  std::string command;             // the command line, written into summary.md
  int64_t resamples = 10000;       // bootstrap resamples
  uint64_t bootstrap_seed = 1;     // core/rng.h seed of every bootstrap (stream 0)
};

// Reads the folders (UsageError when they do not hold one experiment with distinct seeds, or when
// two rows to pair were evaluated on different shapes), writes OUT/summary.md and OUT/summary.csv.
void run_summary(const SummaryOptions& o);

}  // namespace qloss
