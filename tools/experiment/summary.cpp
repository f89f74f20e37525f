// summary.cpp: summary.md and summary.csv over seed folders (summary.h): the frame, the seeds and
// the paper's numbers (sections 1, 2); the paired statistics and the term balance are summary_paired.cpp.
#include "tools/experiment/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "tools/experiment/paper_table1.h"
#include "tools/experiment/summary_report.h"

namespace qloss {

namespace fs = std::filesystem;

std::string cell(double x, const char* format) {
  if (std::isnan(x)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

std::string csv_number(double x) {
  if (std::isnan(x)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

Spread spread(const std::vector<double>& v) {
  Spread s;
  double sum = 0;
  for (double x : v) {
    if (std::isnan(x)) continue;
    s.min = s.n == 0 || x < s.min ? x : s.min;
    s.max = s.n == 0 || x > s.max ? x : s.max;
    sum += x;
    ++s.n;
  }
  if (s.n > 0) s.mean = sum / double(s.n);
  return s;
}

std::string spread_cell(const Spread& s) {
  if (s.n == 0) return "—";
  if (s.n == 1) return cell(s.mean);
  return cell(s.mean) + " [" + cell(s.min) + "–" + cell(s.max) + "]";
}

void Report::csv_line(const std::vector<std::string>& cells) {
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i) csv += ',';
    const bool quote = cells[i].find_first_of(",\"") != std::string::npos;
    if (!quote) {
      csv += cells[i];
      continue;
    }
    csv += '"';
    for (char c : cells[i]) csv += c == '"' ? std::string("\"\"") : std::string(1, c);
    csv += '"';
  }
  csv += '\n';
}

std::vector<std::pair<const SeedFolder*, const TableLine*>> Report::lines_of(const std::string& block,
                                                                            const std::string& row) const {
  std::vector<std::pair<const SeedFolder*, const TableLine*>> found;
  for (const SeedFolder& s : seeds)
    if (const TableLine* t = s.find(block, row)) found.push_back({&s, t});
  return found;
}

namespace {

// table1.md's column titles for table1.csv's metric names (others are shown as named).
std::string metric_title(const std::string& name) {
  static const std::pair<const char*, const char*> titles[] = {
      {"cd_x1e3_median", "CD x10^3 median"},      {"cd_x1e3_max", "CD x10^3 max"},
      {"metro_x10_median", "Metro x10 median"},   {"metro_x10_max", "Metro x10 max"},
      {"fscore_1pct_median", "F-score 1% median"}, {"edge_recall_1pct_median", "edge recall 1%"},
      {"edge_recall_2pct_median", "edge recall 2%"}, {"edge_distance_mean_median", "edge dist. mean"},
      {"edge_distance_max_max", "edge dist. max"}, {"corner_recall_1pct_median", "corner recall 1%"}};
  for (const auto& [key, title] : titles)
    if (name == key) return title;
  return name;
}

// "3", or "1 of 3 (seed 1)" for a row that not every seed has.
std::string seeds_cell(const std::vector<std::pair<const SeedFolder*, const TableLine*>>& lines, size_t all) {
  if (lines.size() == all) return std::to_string(all);
  std::string which;
  for (const auto& [s, t] : lines) which += (which.empty() ? "" : ", ") + std::to_string(s->seed);
  return std::to_string(lines.size()) + " of " + std::to_string(all) + " (seed " + which + ")";
}

std::string epochs_cell(const std::vector<std::pair<const SeedFolder*, const TableLine*>>& lines) {
  int64_t lo = lines[0].second->epochs, hi = lo;
  for (const auto& [s, t] : lines) {
    lo = std::min(lo, t->epochs);
    hi = std::max(hi, t->epochs);
  }
  return lo == hi ? std::to_string(lo) : std::to_string(lo) + "–" + std::to_string(hi) + " (differ!)";
}

// Section 1: per block and row, each metric's mean [min–max] over the seeds that have the row.
void seeds_section(Report& r) {
  const std::vector<std::string>& metrics = r.seeds[0].metrics;
  r.md << "\n## 1. Seeds: mean [min–max] over the seeds that have the row\n";
  for (const std::string& block : r.blocks) {
    r.md << "\n### Test block `" << block << "`\n\n| network | lr | seeds | epochs |";
    for (const std::string& m : metrics) r.md << " " << metric_title(m) << " |";
    r.md << "\n|---|---|---|---|";
    for (size_t m = 0; m < metrics.size(); ++m) r.md << "---|";
    r.md << "\n";
    for (const Row& row : r.rows) {
      const auto lines = r.lines_of(block, row.id);
      if (lines.empty()) continue;
      r.md << "| " << row.label << " | " << cell(row.lr, "%g") << " | " << seeds_cell(lines, r.seeds.size()) << " | "
           << epochs_cell(lines) << " |";
      for (size_t m = 0; m < metrics.size(); ++m) {
        std::vector<double> v;
        for (const auto& [s, t] : lines) v.push_back(t->values[m]);
        const Spread sp = spread(v);
        r.md << " " << spread_cell(sp) << (sp.n < int64_t(lines.size()) ? " (n=" + std::to_string(sp.n) + ")" : "") << " |";
        r.csv_line({"seeds", block, row.id, "all", metrics[m], std::to_string(sp.n), csv_number(sp.mean),
                    csv_number(sp.min), csv_number(sp.max), "", "", "", ""});
      }
      r.md << "\n";
    }
  }
}

const PaperRow* paper_row(const std::string& label) {
  for (const PaperRow& p : kPaperTable1)
    if (label == p.label) return &p;
  return nullptr;
}

// Section 2: CD and Metro beside the paper's Table 1, rows matched by the paper's label and lr.
void paper_section(Report& r) {
  const char* const names[] = {"cd_x1e3_median", "cd_x1e3_max", "metro_x10_median", "metro_x10_max"};
  std::vector<size_t> at;
  for (const char* n : names)
    for (size_t m = 0; m < r.seeds[0].metrics.size(); ++m)
      if (r.seeds[0].metrics[m] == n) at.push_back(m);
  r.md << "\n## 2. The paper's numbers beside ours\n\nThe paper: " << kPaperCitation << ".\n";
  if (at.size() != 4) {
    r.md << "\ntable1.csv lacks one of cd_x1e3_median, cd_x1e3_max, metro_x10_median, metro_x10_max: nothing to compare.\n";
    return;
  }
  auto paper_values = [](const PaperRow& p) { return std::vector<double>{p.cd_median, p.cd_max, p.metro_median, p.metro_max}; };
  for (const std::string& block : r.blocks) {
    r.md << "\n### Test block `" << block << "` (ours: mean [min–max] over seeds; the paper's: its ABC test set)\n\n"
            "| network | lr | seeds | CD x10^3 median | paper | CD x10^3 max | paper | Metro x10 median | paper | "
            "Metro x10 max | paper | the paper's row |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::vector<const PaperRow*> shown;
    for (const Row& row : r.rows) {
      const auto lines = r.lines_of(block, row.id);
      if (lines.empty()) continue;
      const PaperRow* p = paper_row(row.label);
      std::string note;
      if (p) {
        shown.push_back(p);
        note = std::abs(p->lr - row.lr) <= 1e-9 * p->lr ? "the same loss and lr"
                                                         : "the same loss at lr " + cell(p->lr, "%g") + ": the lr differs";
      } else {
        const size_t cut = row.label.find(" (lr ");
        const PaperRow* loss = cut == std::string::npos ? nullptr : paper_row(row.label.substr(0, cut));
        note = loss ? "none: ours only; the paper has " + std::string(loss->label) + " at lr " + cell(loss->lr, "%g") + " only"
                    : "none: not in the paper";
      }
      r.md << "| " << row.label << " | " << cell(row.lr, "%g") << " | " << seeds_cell(lines, r.seeds.size()) << " |";
      for (size_t k = 0; k < 4; ++k) {
        std::vector<double> v;
        for (const auto& [s, t] : lines) v.push_back(t->values[at[k]]);
        r.md << " " << spread_cell(spread(v)) << " | " << (p ? cell(paper_values(*p)[k]) : "—") << " |";
      }
      r.md << " " << note << " |\n";
    }
    for (const PaperRow& p : kPaperTable1) {
      if (std::find(shown.begin(), shown.end(), &p) != shown.end()) continue;
      r.md << "| " << p.label << " | " << cell(p.lr, "%g") << " | 0 |";
      for (double x : paper_values(p)) r.md << " — | " << cell(x) << " |";
      r.md << " the paper's only: in no seed's table1.csv |\n";
    }
  }
  for (const PaperRow& p : kPaperTable1) {
    const std::vector<double> v = paper_values(p);
    for (size_t k = 0; k < 4; ++k)
      r.csv_line({"paper", "", p.id, "", names[k], "", csv_number(v[k]), "", "", "", "", "", ""});
  }
}

}  // namespace

std::string summary_explanation(const SummaryOptions& o) {
  std::ostringstream s;
  s << "How to read it. Numbers have 3 significant digits; — is a value not measured. Seeds are few, so "
       "nothing here is a test over seeds: a seed is a whole training run (initial weights, order of the shapes), "
       "and the statistics below treat the test shape as the unit.\n\n"
       "1. **Seeds.** Each table1.csv cell (itself a median or max over a block's test shapes) as the mean over "
       "the seeds that have the row, with the smallest and largest seed's value in brackets: a range, not a "
       "confidence interval. A row some seeds lack says which seeds have it.\n"
       "2. **The paper's numbers** (its Table 1, ABC test set, a much larger training set and model) beside our "
       "means, rows matched by the paper's label and learning rate. Our data, preset and epochs differ, so compare "
       "the order of the rows rather than the values; a row at a learning rate the paper did not use has no paper "
       "cells (—).\n"
       "3. **Quadric + Chamfer (Q+C) against Chamfer (C), shape by shape.** The same seed, the same test shapes "
       "(eval.csv lines joined by shape name): each shape gives one paired difference d = Q+C − C. Shapes without "
       "the value (no sharp edges or corners) are left out; n is how many remain. Q+C is better on a shape with a "
       "lower CD or Metro, a higher recall; equal values are ties (common for corner recall, 0 against 0). The "
       "median of d comes with a 95 % percentile bootstrap interval: "
    << o.resamples << " resamples of the n differences drawn with replacement (core/rng.h, seed " << o.bootstrap_seed
    << ", so the same files give the same interval), the median of each, and the interval between their 2.5 % and "
       "97.5 % points. The sign test asks whether a shape is as likely to be better as worse: the exact two-sided "
       "binomial p-value, ties dropped (p = min(1, 2 Σ_{i≤k} C(m, i) / 2^m), m = better + worse, k the smaller "
       "count). Both describe one trained network per seed on these shapes; the table across seeds says whether the "
       "direction held in each seed. The pooled line joins all seeds' pairs: the same shapes once per seed, so "
       "its pairs are not independent and its interval and p are too narrow — a description, not a test.\n"
       "4. **Term balance.** For each two-term row, the weighted quadric (surface, normal) term over the weighted "
       "Chamfer term, from metrics.csv's unweighted epoch means. The calibration (the row's config.json) sets the "
       "weight so that this ratio is 1 over the train split with the initialised model; the first epoch's mean is "
       "taken while training, so it is near 1, not 1. Where it ends says which term the network reduced more.\n";
  return s.str();
}

void run_summary(const SummaryOptions& o) {
  if (o.seeds.empty()) throw UsageError("give at least one seed folder (made by qloss experiment table1)");
  if (o.out.empty()) throw UsageError("--out DIR is required");
  Report r{o, {}, {}, {}, {}, {}};
  for (const std::string& dir : o.seeds) r.seeds.push_back(read_seed_folder(dir));
  check_seed_folders(r.seeds);
  for (const SeedFolder& s : r.seeds)
    for (const TableLine& t : s.lines) {
      if (std::find(r.blocks.begin(), r.blocks.end(), t.block) == r.blocks.end()) r.blocks.push_back(t.block);
      if (std::none_of(r.rows.begin(), r.rows.end(), [&](const Row& x) { return x.id == t.row; }))
        r.rows.push_back({t.row, t.label, t.lr, t.weights});
    }
  r.csv_line({"section", "block", "row", "seed", "metric", "n", "value", "low", "high", "better", "worse", "ties", "p"});
  r.md << "# Table 1 over " << r.seeds.size() << " seeds, and Quadric + Chamfer against Chamfer shape by shape\n\n"
       << "Command: `" << o.command << "`\n\nSeed folders (qloss experiment table1, the same experiment.json but the seed):";
  for (size_t i = 0; i < r.seeds.size(); ++i)
    r.md << (i ? ", `" : " `") << r.seeds[i].dir << "` (seed " << r.seeds[i].seed << ")";
  r.md << ".\n\n" << summary_explanation(o);
  seeds_section(r);
  paper_section(r);
  paired_section(r);
  balance_section(r);
  fs::create_directories(o.out);
  const std::string md = (fs::path(o.out) / "summary.md").string(), csv = (fs::path(o.out) / "summary.csv").string();
  write_file_atomically(md, r.md.str());
  write_file_atomically(csv, r.csv);
  std::printf("%s\n%s\n", md.c_str(), csv.c_str());
}

}  // namespace qloss
