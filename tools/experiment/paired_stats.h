// paired_stats.h: the statistics of `qloss experiment summary` — two networks compared shape by
// shape on the same test shapes (the shape is the unit; seeds are few, so no test is over seeds).
//
// For paired values a_i (one network) and b_i (the other) of the n shapes where both are defined:
//   d_i = a_i − b_i, the paired difference; "better" is a_i < b_i when lower is better (Chamfer,
//   Metro), a_i > b_i when higher is (recall); a_i = b_i is a tie, counted apart.
//   median        the median of the d_i (the mean of the two middle values for an even n)
//   interval      a 95 % percentile bootstrap interval of that median (Efron 1979): R resamples of
//                 the n differences drawn with replacement, the median of each, sorted; the interval
//                 runs from the (k+1)-th to the (R−k)-th of them, k = floor(R · 0.025), so as many
//                 resampled medians lie below it as above it. The draws come from core/rng.h with a
//                 fixed seed, so the same numbers give the same interval.
//   sign test     the exact two-sided binomial test of "better and worse are equally likely", ties
//                 dropped: with m = better + worse shapes and k = min(better, worse),
//                 p = min(1, 2 · Σ_{i≤k} C(m, i) / 2^m); p = 1 when m = 0.
#pragma once
#include <cstdint>
#include <vector>

namespace qloss {

// The exact two-sided sign-test p-value of `better` against `worse` (ties already dropped).
double sign_test_p(int64_t better, int64_t worse);

struct Interval {
  double lo, hi;
};

// The medians of `resamples` resamples of x (not empty), each of x.size() values drawn with
// replacement from Rng(seed, 0), sorted.
std::vector<double> bootstrap_medians(const std::vector<double>& x, int64_t resamples, uint64_t seed);

// The percentile interval of coverage `level` (e.g. 0.95) of R sorted values: the (k+1)-th to the
// (R−k)-th, k = floor(R · (1 − level) / 2).
Interval percentile_interval(const std::vector<double>& sorted, double level);

// percentile_interval(bootstrap_medians(x, resamples, seed), level).
Interval bootstrap_median_interval(const std::vector<double>& x, int64_t resamples, double level, uint64_t seed);

struct PairedStats {
  int64_t n = 0;                        // shapes where both values are defined (not NaN)
  int64_t better = 0, worse = 0, ties = 0;  // of the n, for network a
  double median = 0, lo = 0, hi = 0;    // median of a − b and its interval; NaN when n = 0
  double p = 1;                         // sign_test_p(better, worse)
};

// a, b: one value per shape, in the same shape order; NaN for a shape without the value.
PairedStats paired_stats(const std::vector<double>& a, const std::vector<double>& b, bool lower_is_better,
                         int64_t resamples, uint64_t seed);

}  // namespace qloss
