// run_records.h: what a run folder records about its losses — the running sums of an epoch (kept
// exactly in a checkpoint, so a resumed epoch's means are bit-identical), metrics.csv's header and
// rows, and the progress line's text.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "losses/combined.h"

namespace qloss {

// Running sums of loss values over the samples of an epoch: [total, term 0, term 1, ...].
struct LossSums {
  std::vector<double> sum;
  double count = 0.0;

  void add(const LossValues& v, double weight_of_total, int64_t samples);
  double mean(size_t i) const;
  std::string encode() const;  // hex floats: decode gives the same bits back
  static LossSums decode(const std::string& text);
};

// Exact text for a double (hex float), so checkpoints restore sums bit for bit.
std::string exact(double x);

// metrics.csv: "epoch,lr,train_loss,train_<term>...,test_loss,test_<term>..." for the terms with a
// non-zero weight, and one epoch's row (empty test cells without test samples).
std::string csv_header(const LossWeights& w);
std::string metrics_row(int64_t epoch, double lr, const LossSums& train, const LossSums& test);
// timing.csv's row: "epoch,seconds,shapes_per_second".
std::string timing_row(int64_t epoch, double seconds, double shapes);

// `header` and the first `rows` rows of the CSV file at path (a missing file has none). With
// `strict`, fewer rows than that is an error: the file lost epochs that the checkpoint has.
std::string first_rows(const std::filesystem::path& path, int64_t rows, const std::string& header, bool strict);

// "chamfer 1.2345 quadric 0.5432": each term's mean, named as in `names`.
std::string loss_text(const LossSums& s, const LossValues& names);

}  // namespace qloss
