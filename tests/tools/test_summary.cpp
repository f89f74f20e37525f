// test_summary.cpp: the statistics of `qloss experiment summary` (tools/experiment/paired_stats.h) —
// the sign test against binomial sums done by hand, the bootstrap medians against their exact
// distribution, the percentile interval's ranks, the paired counts.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "core/rng.h"
#include "tests/test_util.h"
#include "tools/experiment/paired_stats.h"
#include "tools/train/evaluate.h"  // median_defined

namespace qloss::test {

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

}  // namespace qloss::test
