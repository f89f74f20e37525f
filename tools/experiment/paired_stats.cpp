// paired_stats.cpp: sign test, bootstrap interval of the median, the paired comparison (paired_stats.h).
#include "tools/experiment/paired_stats.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "tools/train/evaluate.h"  // median_defined

namespace qloss {

double sign_test_p(int64_t better, int64_t worse) {
  QLOSS_CHECK(better >= 0 && worse >= 0, "sign test: expected counts >= 0, found ", better, " and ", worse);
  const int64_t m = better + worse, k = std::min(better, worse);
  if (m == 0) return 1.0;
  // Σ_{i≤k} C(m, i) / 2^m, each term in logarithms (C(m, i) overflows a double from m ≈ 1030):
  // log C(m, i+1) = log C(m, i) + log(m − i) − log(i + 1).
  double log_c = 0.0, tail = 0.0;
  const double log_half_m = double(m) * std::log(0.5);
  for (int64_t i = 0; i <= k; ++i) {
    tail += std::exp(log_c + log_half_m);
    log_c += std::log(double(m - i)) - std::log(double(i + 1));
  }
  return std::min(1.0, 2.0 * tail);
}

std::vector<double> bootstrap_medians(const std::vector<double>& x, int64_t resamples, uint64_t seed) {
  QLOSS_CHECK(!x.empty(), "bootstrap: expected at least one value, found none");
  QLOSS_CHECK(resamples >= 1, "bootstrap: expected at least one resample, found ", resamples);
  QLOSS_CHECK(x.size() <= UINT32_MAX, "bootstrap: at most 2^32 - 1 values, found ", x.size());
  Rng rng(seed, 0);
  const uint32_t n = uint32_t(x.size());
  std::vector<double> medians(static_cast<size_t>(resamples)), draw(n);
  for (double& m : medians) {
    for (double& d : draw) d = x[rng.below(n)];
    m = median_defined(draw);
  }
  std::sort(medians.begin(), medians.end());
  return medians;
}

Interval percentile_interval(const std::vector<double>& sorted, double level) {
  QLOSS_CHECK(!sorted.empty() && level > 0 && level < 1, "percentile interval: expected values and a level in (0, 1), found ",
              sorted.size(), " values and ", level);
  // + 1e-9: 1 − 0.9 is 0.0999..., and 40 · 0.0999... / 2 must still give k = 2.
  const size_t k = size_t(std::floor(double(sorted.size()) * (1.0 - level) / 2.0 + 1e-9));
  return {sorted[k], sorted[sorted.size() - 1 - k]};
}

Interval bootstrap_median_interval(const std::vector<double>& x, int64_t resamples, double level, uint64_t seed) {
  return percentile_interval(bootstrap_medians(x, resamples, seed), level);
}

PairedStats paired_stats(const std::vector<double>& a, const std::vector<double>& b, bool lower_is_better,
                         int64_t resamples, uint64_t seed) {
  QLOSS_CHECK(a.size() == b.size(), "paired statistics: expected as many values of each network, found ", a.size(),
              " and ", b.size());
  PairedStats s;
  std::vector<double> d;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) continue;
    d.push_back(a[i] - b[i]);
    const bool a_lower = a[i] < b[i], a_higher = a[i] > b[i];
    s.ties += !a_lower && !a_higher;
    s.better += lower_is_better ? a_lower : a_higher;
    s.worse += lower_is_better ? a_higher : a_lower;
  }
  s.n = int64_t(d.size());
  s.p = sign_test_p(s.better, s.worse);
  if (d.empty()) {
    s.median = s.lo = s.hi = std::nan("");
    return s;
  }
  s.median = median_defined(d);
  const Interval ci = bootstrap_median_interval(d, resamples, 0.95, seed);
  s.lo = ci.lo;
  s.hi = ci.hi;
  return s;
}

}  // namespace qloss
