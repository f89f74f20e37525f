// metrics_csv.h: read the metrics.csv that `qloss train` writes (tools/train/trainer.cpp).
//
// The header is "epoch,lr,train_loss,train_<term>...,test_loss,test_<term>..." and each following
// line one epoch, with the same number of comma-separated cells; a cell may be empty (a value not
// measured, e.g. the test loss when there is no test split), which reads as NaN. Every other cell
// must be a number; errors give "path:line:" and the column.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace qloss {

struct MetricsTable {
  std::vector<std::string> columns;         // header names in file order; columns[0] is "epoch"
  std::vector<std::vector<double>> values;  // values[column][row], one row per epoch; NaN = empty

  // The values of the named column, or nullptr when there is none.
  const std::vector<double>* column(std::string_view name) const;
  size_t rows() const { return values.empty() ? 0 : values[0].size(); }
};

// text: the whole file; what: its name in errors.
MetricsTable parse_metrics_csv(std::string_view text, const std::string& what);
MetricsTable read_metrics_csv(const std::string& path);

}  // namespace qloss
