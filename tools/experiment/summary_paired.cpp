// summary_paired.cpp: sections 3 and 4 of summary.md (summary.h): Quadric + Chamfer against Chamfer
// shape by shape (paired_stats.h), and the ratio of the two weighted terms of each two-term row.
#include <algorithm>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "tools/experiment/paired_stats.h"
#include "tools/experiment/summary_report.h"
#include "tools/render/metrics_csv.h"
#include "tools/train/train_config.h"  // format_loss_weights

namespace qloss {

namespace fs = std::filesystem;

namespace {

struct PairedMetric {
  const char* column;  // of eval.csv
  const char* title;
  bool lower_is_better;
};
constexpr PairedMetric kPairedMetrics[] = {{"chamfer_x1e3", "CD x10^3", true},
                                           {"metro_x10", "Metro x10", true},
                                           {"edge_recall_1pct", "edge recall 1%", false},
                                           {"corner_recall_1pct", "corner recall 1%", false}};

bool only_chamfer_and(const LossWeights& w, bool quadric) {
  return w.chamfer != 0 && (w.quadric != 0) == quadric && w.surface == 0 && w.normal == 0 && w.l1 == 0;
}

std::string eval_path(const SeedFolder& s, const std::string& row, const std::string& block) {
  return (fs::path(s.dir) / "rows" / row / ("eval_" + block) / "eval.csv").string();
}

// For each shape of `base`, its line in `other`; UsageError when the two files hold other shapes.
std::vector<size_t> join_shapes(const EvalTable& base, const EvalTable& other) {
  std::map<std::string, size_t> at;
  for (size_t i = 0; i < other.shapes.size(); ++i) at[other.shapes[i]] = i;
  std::vector<size_t> index;
  for (const std::string& name : base.shapes) {
    const auto it = at.find(name);
    if (it == at.end())
      throw UsageError("cannot pair " + other.path + " with " + base.path + ": shape '" + name + "' is only in the second");
    index.push_back(it->second);
  }
  if (other.shapes.size() != base.shapes.size())
    throw UsageError("cannot pair " + other.path + " (" + std::to_string(other.shapes.size()) + " shapes) with " +
                     base.path + " (" + std::to_string(base.shapes.size()) + "): the first holds shapes the second lacks");
  return index;
}

std::string signed_cell(double x) { return x == 0 ? "0" : cell(x, "%+.3g"); }

std::string count_cell(int64_t k, int64_t n) {
  return std::to_string(k) + (n > 0 ? " (" + cell(100.0 * double(k) / double(n), "%.0f") + " %)" : "");
}

// One line of a block's paired table, and of summary.csv.
// seed: as summary.md shows it; csv_seed: as summary.csv does.
void paired_line(Report& r, const std::string& block, const Row& row, const PairedMetric& m, const std::string& seed,
                 const std::string& csv_seed, const PairedStats& s) {
  r.md << "| " << row.label << " | " << m.title << " | " << seed << " | " << s.n << " | " << count_cell(s.better, s.n)
       << " | " << count_cell(s.worse, s.n) << " | " << count_cell(s.ties, s.n) << " | " << signed_cell(s.median)
       << " [" << signed_cell(s.lo) << ", " << signed_cell(s.hi) << "] | " << cell(s.p) << " |\n";
  r.csv_line({"paired", block, row.id, csv_seed, m.column,
              std::to_string(s.n), csv_number(s.median), csv_number(s.lo), csv_number(s.hi), std::to_string(s.better),
              std::to_string(s.worse), std::to_string(s.ties), csv_number(s.p)});
}

// "yes: lower in every seed (Q+C better)", or "no" — the sign of the median difference per seed.
std::string sign_verdict(const std::vector<PairedStats>& per_seed, bool lower_is_better) {
  int below = 0, above = 0, defined = 0;
  for (const PairedStats& s : per_seed) {
    if (std::isnan(s.median)) continue;
    ++defined;
    below += s.median < 0;
    above += s.median > 0;
  }
  if (defined == 0) return "no values";
  if (below == 0 && above == 0) return "no difference: 0 in every seed";
  const std::string of = defined < int(per_seed.size()) ? " of the " + std::to_string(defined) + " seeds with values" : "";
  if (below == defined) return "yes: Q+C lower in every seed" + of + (lower_is_better ? " (better)" : " (worse)");
  if (above == defined) return "yes: Q+C higher in every seed" + of + (lower_is_better ? " (worse)" : " (better)");
  return "no: " + std::to_string(below) + " lower, " + std::to_string(above) + " higher, " +
         std::to_string(defined - below - above) + " zero";
}

struct SeedPair {
  const SeedFolder* seed;
  EvalTable qc, chamfer;
  std::vector<size_t> index;  // chamfer's shape i is qc's line index[i]
};

}  // namespace

void paired_section(Report& r) {
  r.md << "\n## 3. Quadric + Chamfer against Chamfer, shape by shape\n";
  const auto base = std::find_if(r.rows.begin(), r.rows.end(), [](const Row& x) { return only_chamfer_and(x.weights, false); });
  std::vector<const Row*> compared;
  for (const Row& x : r.rows)
    if (only_chamfer_and(x.weights, true)) compared.push_back(&x);
  if (base == r.rows.end() || compared.empty()) {
    r.md << "\nThe seed folders lack a Chamfer row or a Quadric + Chamfer row: nothing to pair.\n";
    return;
  }
  for (const std::string& block : r.blocks) {
    r.md << "\n### Test block `" << block << "`: Q+C − C per shape\n\n"
            "| network | metric | seed | n | Q+C better | Q+C worse | ties | median of Q+C − C [95 % bootstrap interval] | "
            "sign-test p |\n|---|---|---|---|---|---|---|---|---|\n";
    std::ostringstream across;
    for (const Row* row : compared) {
      std::vector<SeedPair> pairs;
      for (const SeedFolder& s : r.seeds) {
        if (!s.find(block, row->id) || !s.find(block, base->id)) continue;
        SeedPair p{&s, read_eval_csv(eval_path(s, row->id, block)), read_eval_csv(eval_path(s, base->id, block)), {}};
        p.index = join_shapes(p.chamfer, p.qc);
        pairs.push_back(std::move(p));
      }
      for (const PairedMetric& m : kPairedMetrics) {
        std::vector<double> all_qc, all_chamfer;
        std::vector<PairedStats> per_seed;
        std::string medians;
        for (const SeedPair& p : pairs) {
          const std::vector<double>&qc = p.qc.column(m.column), &chamfer = p.chamfer.column(m.column);
          std::vector<double> joined;
          for (size_t i : p.index) joined.push_back(qc[i]);
          all_qc.insert(all_qc.end(), joined.begin(), joined.end());
          all_chamfer.insert(all_chamfer.end(), chamfer.begin(), chamfer.end());
          per_seed.push_back(paired_stats(joined, chamfer, m.lower_is_better, r.o.resamples, r.o.bootstrap_seed));
          paired_line(r, block, *row, m, std::to_string(p.seed->seed), std::to_string(p.seed->seed), per_seed.back());
          medians += (medians.empty() ? "" : ", ") + std::string("seed ") + std::to_string(p.seed->seed) + ": " +
                     signed_cell(per_seed.back().median);
        }
        if (pairs.size() > 1)
          paired_line(r, block, *row, m, "all, pooled (not independent)", "pooled",
                      paired_stats(all_qc, all_chamfer, m.lower_is_better, r.o.resamples, r.o.bootstrap_seed));
        int excludes_zero = 0, significant = 0;
        for (const PairedStats& s : per_seed) {
          excludes_zero += s.lo > 0 || s.hi < 0;
          significant += s.p < 0.05;
        }
        if (!pairs.empty())
          across << "| " << row->label << " | " << m.title << " | " << medians << " | "
                 << sign_verdict(per_seed, m.lower_is_better) << " | " << excludes_zero << " of " << per_seed.size()
                 << " | " << significant << " of " << per_seed.size() << " |\n";
      }
    }
    r.md << "\nAcross seeds (block `" << block << "`): the median of Q+C − C in each seed, whether it has one sign in "
            "every seed, in how many seeds the bootstrap interval excludes 0 and the sign test gives p < 0.05.\n\n"
            "| network | metric | median of Q+C − C per seed | one sign in every seed | interval excludes 0 | p < 0.05 |\n"
            "|---|---|---|---|---|---|\n"
         << across.str();
  }
}

void balance_section(Report& r) {
  r.md << "\n## 4. Term balance of the two-term rows: weight_other · other / (weight_chamfer · chamfer)\n\n"
          "| network | seed | other term's weight | epochs | train, first epoch | train, last epoch | test, first epoch | "
          "test, last epoch |\n|---|---|---|---|---|---|---|---|\n";
  std::ostringstream ends;
  for (const Row& row : r.rows) {
    std::vector<double> first_train, last_train;
    for (const SeedFolder& s : r.seeds) {
      const auto line = std::find_if(s.lines.begin(), s.lines.end(), [&](const TableLine& t) { return t.row == row.id; });
      if (line == s.lines.end()) continue;
      const LossWeights& w = line->weights;
      const std::pair<const char*, double> others[] = {{"quadric", w.quadric}, {"surface", w.surface}, {"normal", w.normal}, {"l1", w.l1}};
      int count = 0;
      std::pair<const char*, double> other{};
      for (const auto& o : others)
        if (o.second != 0) other = o, ++count;
      if (w.chamfer == 0 || count != 1) break;  // not a two-term row with Chamfer
      const std::string path = (fs::path(s.dir) / "rows" / row.id / "metrics.csv").string();
      const MetricsTable m = read_metrics_csv(path);
      auto ratios = [&](const std::string& split) -> std::pair<double, double> {
        const std::vector<double>*c = m.column(split + "_chamfer"), *t = m.column(split + "_" + other.first);
        QLOSS_CHECK(c && t, path, ": expected columns ", split, "_chamfer and ", split, "_", other.first, " for the loss ",
                    format_loss_weights(w));
        QLOSS_CHECK(m.rows() > 0, path, ": no epoch");
        auto at = [&](size_t i) { return other.second * (*t)[i] / (w.chamfer * (*c)[i]); };
        return {at(0), at(m.rows() - 1)};
      };
      const auto [train0, train1] = ratios("train");
      const auto [test0, test1] = ratios("test");
      first_train.push_back(train0);
      last_train.push_back(train1);
      const std::string last = std::to_string(int64_t(m.column("epoch")->back()));
      r.md << "| " << row.label << " | " << s.seed << " | " << cell(other.second, "%.6g") << " | " << last << " | "
           << cell(train0) << " | " << cell(train1) << " | " << cell(test0) << " | " << cell(test1) << " |\n";
      const std::string first = std::to_string(int64_t(m.column("epoch")->front()));
      for (const auto& [name, value] : {std::pair{"train_ratio_epoch_" + first, train0}, {"train_ratio_epoch_" + last, train1},
                                        {"test_ratio_epoch_" + first, test0}, {"test_ratio_epoch_" + last, test1}})
        r.csv_line({"balance", "", row.id, std::to_string(s.seed), name, "", csv_number(value), "", "", "", "", "", ""});
    }
    if (!last_train.empty())
      ends << "- " << row.label << ": train ratio " << spread_cell(spread(first_train)) << " at the first epoch, "
           << spread_cell(spread(last_train)) << " at the last (mean [min–max] over seeds).\n";
  }
  r.md << "\n" << ends.str();
}

}  // namespace qloss
