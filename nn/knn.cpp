// knn.cpp: the k-NN graph in plain loops (knn_plain) and knn(), which picks the tier's.
#include "nn/knn.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/error.h"
#include "core/kernels.h"
#include "core/parallel.h"
#include "core/profile.h"
#include "nn/fast/knn_fast.h"

namespace qloss {

void check_knn_shape(const Tensor& feat, int64_t k) {
  QLOSS_CHECK(feat.rank() == 3, "knn: features of shape ", feat.shape().str(), ", expected [B, N, D]");
  const int64_t N = feat.size(1);
  QLOSS_CHECK(k >= 1 && k <= N, "knn: k = ", k, " must be in [1, ", N, "] for ", N, " points");
}

// For each point i of each shape: d_ij = |f_i|² − 2 f_i·f_j + |f_j|² for every j (the dot product
// one fma chain over the features, in order), then the k smallest by (d_ij, j) — a NaN distance
// counts as +inf. One thread per chunk of rows.
Indices knn_plain(const Tensor& feat, int64_t k) {
  check_knn_shape(feat, k);
  const int64_t B = feat.size(0), N = feat.size(1), D = feat.size(2);
  const float* f = feat.data();
  std::vector<float> sq(static_cast<size_t>(B * N));  // |f_i|²
  for (int64_t i = 0; i < B * N; ++i) {
    float s = 0.0f;
    for (int64_t d = 0; d < D; ++d) s += f[i * D + d] * f[i * D + d];
    sq[size_t(i)] = s;
  }
  Indices out{Shape{B, N, k}, std::vector<int64_t>(size_t(B * N * k))};
  parallel_for(B * N, 16, [&](int64_t r0, int64_t r1) {
    std::vector<std::pair<float, int64_t>> row(static_cast<size_t>(N));  // (distance, j)
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t b = r / N, first = b * N;
      for (int64_t j = 0; j < N; ++j) {
        float dot = 0.0f;
        for (int64_t d = 0; d < D; ++d) dot = std::fma(f[r * D + d], f[(first + j) * D + d], dot);
        const float dist = sq[size_t(r)] - 2.0f * dot + sq[size_t(first + j)];
        row[size_t(j)] = {std::isnan(dist) ? std::numeric_limits<float>::infinity() : dist, j};
      }
      std::partial_sort(row.begin(), row.begin() + k, row.end());  // by distance, then index
      for (int64_t j = 0; j < k; ++j) out.data[size_t(r * k + j)] = row[size_t(j)].second;
    }
  });
  return out;
}

Indices knn(const Tensor& feat, int64_t k) {
  StageTimer timer("knn");  // `qloss bench`'s stage (core/profile.h)
  auto graph = [&] { return plain_kernels() ? knn_plain(feat, k) : knn_fast(feat, k); };
  if (KnnTape* tape = KnnTape::active()) return tape->replay_or_record(graph);  // testing (nn/fast/knn_fast.h)
  return graph();
}

}  // namespace qloss
