// test_summary.cpp: `qloss experiment summary` — its statistics (tools/experiment/paired_stats.h: the
// sign test against binomial sums done by hand, the bootstrap medians against their exact
// distribution, the percentile interval's ranks, the paired counts), and the whole summary
// (tools/experiment/summary.h) of two small seed folders written here, and the folders it refuses.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/rng.h"
#include "tests/test_util.h"
#include "tools/experiment/paired_stats.h"
#include "tools/experiment/summary.h"
#include "tools/experiment/summary_data.h"
#include "tools/train/evaluate.h"  // median_defined

namespace qloss::test {

namespace fs = std::filesystem;

TEST_CASE("sign test: the exact two-sided binomial p-value, by hand") {
  CHECK(sign_test_p(9, 1) == doctest::Approx(22.0 / 1024).epsilon(1e-12));  // 2 (C(10,0) + C(10,1)) / 2^10
  CHECK(sign_test_p(1, 9) == doctest::Approx(22.0 / 1024).epsilon(1e-12));
  CHECK(sign_test_p(0, 5) == doctest::Approx(2.0 / 32).epsilon(1e-12));
  CHECK(sign_test_p(3, 7) == doctest::Approx(2.0 * (1 + 10 + 45 + 120) / 1024).epsilon(1e-12));
  CHECK(sign_test_p(0, 22) == doctest::Approx(2.0 / 4194304).epsilon(1e-12));
  CHECK(sign_test_p(0, 0) == 1.0);  // no shape that is not a tie
  CHECK(sign_test_p(5, 5) == 1.0);  // 2 · P(X ≤ 5) > 1 is cut at 1
  CHECK(sign_test_p(0, 1) == 1.0);
  // n = 60, k = 20 against the sum of exact integer binomials (C(60, i) < 2^64 for every i).
  uint64_t c = 1, sum = 0;
  for (uint64_t i = 0; i <= 20; ++i) {
    sum += c;
    c = c * (60 - i) / (i + 1);  // exact: C(60, i) (60 − i) is divisible by i + 1
  }
  CHECK(sign_test_p(20, 40) == doctest::Approx(2.0 * std::ldexp(double(sum), -60)).epsilon(1e-12));
  // Far past where C(n, k) overflows a double: finite, and 1 at the centre.
  CHECK(sign_test_p(1000, 1000) == 1.0);
  CHECK(sign_test_p(900, 1100) == doctest::Approx(8.457089535503927e-06).epsilon(1e-9));  // Python's exact fractions
  CHECK(sign_test_p(0, 3000) < 1e-300);
}

// P(median of a resample ≤ x_(j)) for n distinct sorted values, n odd: at least (n+1)/2 of the n
// draws are among the j smallest, Bin(n, j/n) ≥ (n+1)/2.
static double resampled_median_cdf(int n, int j) {
  double p = 0, c = 1;  // c = C(n, i)
  for (int i = 0; i <= n; ++i) {
    if (i >= (n + 1) / 2) p += c * std::pow(double(j) / n, i) * std::pow(1.0 - double(j) / n, n - i);
    c = c * (n - i) / (i + 1);
  }
  return p;
}

TEST_CASE("percentile interval: the (k+1)-th to the (R-k)-th of R sorted values, k = floor(R (1 - level) / 2)") {
  std::vector<double> v;
  for (int i = 0; i < 10000; ++i) v.push_back(i);
  CHECK(percentile_interval(v, 0.95).lo == 250);  // 250 values below it
  CHECK(percentile_interval(v, 0.95).hi == 9749);  // 250 above
  v.resize(40);
  CHECK(percentile_interval(v, 0.95).lo == 1);  // k = floor(40 · 0.025) = 1
  CHECK(percentile_interval(v, 0.95).hi == 38);
  CHECK(percentile_interval(v, 0.9).lo == 2);  // 40 · (1 − 0.9) / 2 is 1.999... in doubles
  CHECK(percentile_interval({3.5}, 0.95).lo == 3.5);
  CHECK(percentile_interval({3.5}, 0.95).hi == 3.5);
}

TEST_CASE("bootstrap medians: the exact distribution of a resample's median, the interval that contains the median, deterministic") {
  for (int n : {11, 21}) {
    std::vector<double> x;
    for (int i = 0; i < n; ++i) x.push_back(double((i * 8) % n));  // 0 .. n-1 (8 is prime to n), not in order
    const std::vector<double> m = bootstrap_medians(x, 10000, 1);
    REQUIRE(m.size() == 10000);
    CHECK(std::is_sorted(m.begin(), m.end()));
    // The share of resampled medians at most x_(j) = j − 1, against the exact CDF (5 sampling errors).
    for (int j = 1; j <= n; ++j) {
      const double share = double(std::upper_bound(m.begin(), m.end(), double(j - 1)) - m.begin()) / 1e4;
      const double exact = resampled_median_cdf(n, j);
      CHECK_MESSAGE(std::abs(share - exact) <= 5 * std::sqrt(exact * (1 - exact) / 1e4) + 1e-12, "n ", n, " j ", j);
    }
    // So the 95 % interval is x_(j) for the j where the CDF crosses 0.025 (n = 11: 0.0072 at x_(2),
    // 0.0512 at x_(3)), and the same distance from the top.
    int lo = 1;
    while (resampled_median_cdf(n, lo) < 0.025) ++lo;
    REQUIRE(resampled_median_cdf(n, lo - 1) < 0.02);
    REQUIRE(resampled_median_cdf(n, lo) > 0.03);
    const Interval ci = bootstrap_median_interval(x, 10000, 0.95, 1);
    CHECK(ci.lo == double(lo - 1));
    CHECK(ci.hi == double(n - lo));
    if (n == 11) CHECK(ci.lo == 2.0);  // the hand numbers above
  }
  Rng r(5, 0);
  std::vector<double> y;
  for (int i = 0; i < 30; ++i) y.push_back(double(r.below(1000)));
  const Interval a = bootstrap_median_interval(y, 10000, 0.95, 1), b = bootstrap_median_interval(y, 10000, 0.95, 1);
  CHECK(a.lo <= median_defined(y));
  CHECK(median_defined(y) <= a.hi);
  CHECK(a.lo < a.hi);
  CHECK(a.lo == b.lo);  // the same seed, the same draws
  CHECK(a.hi == b.hi);
}

TEST_CASE("paired statistics: better, worse and ties of a, the median of a - b, NaN pairs left out") {
  const double nan = std::nan("");
  const PairedStats s = paired_stats({9, 9, 11, 10, 8, nan}, {10, 10, 10, 10, 10, 10}, true, 1000, 1);
  CHECK(s.n == 5);
  CHECK(s.better == 3);
  CHECK(s.worse == 1);
  CHECK(s.ties == 1);
  CHECK(s.median == -1.0);
  CHECK(s.p == doctest::Approx(10.0 / 16));
  const PairedStats up = paired_stats({9, 9, 11, 10, 8}, {10, 10, 10, 10, 10}, false, 1000, 1);  // higher is better
  CHECK(up.better == 1);
  CHECK(up.worse == 3);
  const PairedStats none = paired_stats({nan}, {1}, true, 1000, 1);
  CHECK(none.n == 0);
  CHECK(std::isnan(none.median));
  CHECK(none.p == 1.0);
}

static void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

static const char* kTableHeader =
    "block,row,label,lr,loss,epochs,train_seconds,cd_x1e3_median,cd_x1e3_max,metro_x10_median,metro_x10_max\n";
static const char* kChamferEval =
    "shape,chamfer_x1e3,metro_x10,edge_recall_1pct,corner_recall_1pct\n"
    "a,10,1,0.5,nan\nb,10,1,0.5,0.2\nc,10,1,0.5,0.2\nd,10,1,0.5,0.2\ne,10,1,0.5,0.2\n";

// A table1 folder of seed `seed` with block "b" and rows chamfer and quadric_chamfer (and surface
// for seed 1 only). Seed 1's Q+C against Chamfer on CD: a −1, b −1, c +1, d 0, e −2 (its lines in
// another order); seed 2's: +2 on every shape.
static std::string fake_seed(const std::string& base, int seed, const std::string& lr = "0.001") {
  const fs::path dir = fs::path(base) / ("seed" + std::to_string(seed));
  write_text(dir / "experiment.json",
             "{\"experiment\": \"table1\", \"data\": [\"d\"], \"seed\": " + std::to_string(seed) + ", \"lr\": " + lr + "}\n");
  std::string table = kTableHeader;
  table += seed == 1 ? "b,chamfer,Chamfer,0.001,\"chamfer=1,quadric=0,surface=0,normal=0,l1=0\",2,1.0,10,20,3,nan\n"
                     : "b,chamfer,Chamfer,0.001,\"chamfer=1,quadric=0,surface=0,normal=0,l1=0\",2,1.0,14,30,2,5\n";
  table += "b,quadric_chamfer,Quadric + Chamfer,0.0001,\"chamfer=1,quadric=0.5,surface=0,normal=0,l1=0\",2,1.0,11,21,4,6\n";
  if (seed == 1) table += "b,surface,Surface,0.001,\"chamfer=0,quadric=0,surface=1,normal=0,l1=0\",2,1.0,50,60,7,8\n";
  write_text(dir / "table1.csv", table);
  write_text(dir / "rows/chamfer/eval_b/eval.csv", kChamferEval);
  write_text(dir / "rows/quadric_chamfer/eval_b/eval.csv",
             seed == 1 ? "shape,chamfer_x1e3,metro_x10,edge_recall_1pct,corner_recall_1pct\n"
                         "e,8,1,0.5,0\na,9,1,0.5,nan\nb,9,1,0.5,0.4\nc,11,1,0.5,0.4\nd,10,1,0.5,0.2\n"
                       : "shape,chamfer_x1e3,metro_x10,edge_recall_1pct,corner_recall_1pct\n"
                         "a,12,2,0.4,nan\nb,12,2,0.4,0.1\nc,12,2,0.4,0.1\nd,12,2,0.4,0.1\ne,12,2,0.4,0.1\n");
  // Unweighted term means: weighted quadric / chamfer = 0.5 · 200 / 100 = 1 at epoch 1, 0.5 · 40 / 50 = 0.4 at 2.
  write_text(dir / "rows/quadric_chamfer/metrics.csv",
             "epoch,lr,train_loss,train_chamfer,train_quadric,test_loss,test_chamfer,test_quadric\n"
             "1,0.0001,200,100,200,190,100,180\n2,0.0001,70,50,40,,,\n");
  return dir.string();
}

// summary.csv's line that starts with these cells (section, block, row, seed, metric).
static std::vector<std::string> csv_line(const std::string& csv, const std::vector<std::string>& key) {
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = csv_cells(line);
    if (std::equal(key.begin(), key.end(), cells.begin())) return cells;
  }
  FAIL("no line ", key[0], ",", key[1], ",", key[2], ",", key[3], ",", key[4], " in summary.csv");
  return {};
}

TEST_CASE("summary of two seed folders: mean, min and max over seeds, a row one seed lacks, the paired counts, the term ratio") {
  const std::string base = temp_dir("summary_two"), out = base + "/out";
  SummaryOptions o;
  o.seeds = {fake_seed(base, 1), fake_seed(base, 2)};
  o.out = out;
  o.command = "qloss experiment summary (test)";
  run_summary(o);
  const std::string csv = bytes_of(out + "/summary.csv"), md = bytes_of(out + "/summary.md");
  INFO(md);
  // Seeds: CD median 10 and 14; the Metro max is nan in seed 1, so over one seed only.
  const auto cd = csv_line(csv, {"seeds", "b", "chamfer", "all", "cd_x1e3_median"});
  CHECK(cd[5] == "2");
  CHECK(cd[6] == "12");
  CHECK(cd[7] == "10");
  CHECK(cd[8] == "14");
  CHECK(csv_line(csv, {"seeds", "b", "chamfer", "all", "metro_x10_max"})[5] == "1");
  CHECK(csv_line(csv, {"seeds", "b", "surface", "all", "cd_x1e3_median"})[6] == "50");
  CHECK(md.find("| Chamfer | 0.001 | 2 | 2 | 12 [10–14] |") != std::string::npos);
  CHECK(md.find("| Surface | 0.001 | 1 of 2 (seed 1) |") != std::string::npos);
  // The paper's cells beside ours, matched by label and lr.
  CHECK(md.find("| Chamfer | 0.001 | 2 | 12 [10–14] | 1.97 |") != std::string::npos);
  CHECK(csv_line(csv, {"paper", "", "quadric_chamfer", "", "metro_x10_median"})[6] == "2.96");
  // Paired, seed 1: shapes joined by name (Q+C's lines are in another order).
  const auto p1 = csv_line(csv, {"paired", "b", "quadric_chamfer", "1", "chamfer_x1e3"});
  CHECK(p1[5] == "5");
  CHECK(p1[6] == "-1");  // median of −1, −1, +1, 0, −2
  CHECK(p1[9] == "3");   // better
  CHECK(p1[10] == "1");  // worse
  CHECK(p1[11] == "1");  // ties
  CHECK(p1[12] == "0.625");
  const auto corner = csv_line(csv, {"paired", "b", "quadric_chamfer", "1", "corner_recall_1pct"});
  CHECK(corner[5] == "4");  // shape a has no corners
  CHECK(corner[9] == "2");
  CHECK(corner[10] == "1");
  const auto p2 = csv_line(csv, {"paired", "b", "quadric_chamfer", "2", "chamfer_x1e3"});
  CHECK(p2[6] == "2");
  CHECK(p2[10] == "5");
  CHECK(p2[12] == "0.0625");
  const auto pooled = csv_line(csv, {"paired", "b", "quadric_chamfer", "pooled", "chamfer_x1e3"});
  CHECK(pooled[5] == "10");
  CHECK(pooled[9] == "3");
  CHECK(pooled[10] == "6");
  CHECK(md.find("all, pooled (not independent)") != std::string::npos);
  CHECK(md.find("| Quadric + Chamfer | CD x10^3 | seed 1: -1, seed 2: +2 | no: 1 lower, 1 higher, 0 zero |") != std::string::npos);
  CHECK(md.find("| Quadric + Chamfer | Metro x10 | seed 1: 0, seed 2: +1 |") != std::string::npos);
  // Term balance from metrics.csv: 1 then 0.4 on train; the test cells of epoch 2 are empty.
  CHECK(csv_line(csv, {"balance", "", "quadric_chamfer", "1", "train_ratio_epoch_1"})[6] == "1");
  CHECK(csv_line(csv, {"balance", "", "quadric_chamfer", "2", "train_ratio_epoch_2"})[6] == "0.4");
  CHECK(csv_line(csv, {"balance", "", "quadric_chamfer", "1", "test_ratio_epoch_1"})[6] == "0.9");
  CHECK(csv_line(csv, {"balance", "", "quadric_chamfer", "1", "test_ratio_epoch_2"})[6] == "nan");
  // The same inputs, the same bytes.
  o.out = base + "/again";
  run_summary(o);
  CHECK(bytes_of(base + "/again/summary.md") == md);
  CHECK(bytes_of(base + "/again/summary.csv") == csv);
}

TEST_CASE("summary refuses other settings, a seed given twice, rows evaluated on other shapes, a folder without a table") {
  const std::string base = temp_dir("summary_refused");
  SummaryOptions o;
  o.out = base + "/out";
  const std::string one = fake_seed(base, 1), two = fake_seed(base, 2);
  o.seeds = {one, fake_seed(base + "/other", 3, "0.01")};
  CHECK_THROWS_AS_MESSAGE(run_summary(o), UsageError, "other lr");
  const std::string lr_message = "\"lr\" is 0.001 in " + one + "/experiment.json but 0.01 in";
  CHECK_THROWS_WITH(run_summary(o), doctest::Contains(lr_message.c_str()));
  o.seeds = {one, two, one};
  CHECK_THROWS_WITH_AS(run_summary(o), doctest::Contains("both hold seed 1"), UsageError);
  const std::string copy = base + "/copy/seed1";
  fs::create_directories(copy);
  fs::copy(one, copy, fs::copy_options::recursive);
  o.seeds = {one, copy};
  CHECK_THROWS_WITH_AS(run_summary(o), doctest::Contains("both hold seed 1"), UsageError);
  // Seed 2's Q+C evaluated on one shape fewer: no pairing.
  write_text(fs::path(two) / "rows/quadric_chamfer/eval_b/eval.csv",
             "shape,chamfer_x1e3,metro_x10,edge_recall_1pct,corner_recall_1pct\na,1,1,1,1\nb,1,1,1,1\n");
  o.seeds = {one, two};
  CHECK_THROWS_WITH_AS(run_summary(o), doctest::Contains("shape 'c' is only in the second"), UsageError);
  write_text(fs::path(two) / "rows/quadric_chamfer/eval_b/eval.csv",
             std::string(kChamferEval) + "f,1,1,1,1\n");
  CHECK_THROWS_WITH_AS(run_summary(o), doctest::Contains("the first holds shapes the second lacks"), UsageError);
  o.seeds = {one, base + "/nothing"};
  CHECK_THROWS_WITH_AS(run_summary(o), doctest::Contains("is not a finished qloss experiment table1 folder"), UsageError);
  CHECK_FALSE(fs::exists(o.out));  // nothing written by a refused summary
}

}  // namespace qloss::test
