// knn.cpp: blocked distance rows by GEMM, then a one-pass selection of the k closest per row.
#include "nn/knn.h"

#include <Eigen/Core>
#include <algorithm>

#include "core/error.h"
#include "core/parallel.h"

namespace qloss {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Rows are processed kRows at a time: one (kRows x N) block of distances per job, so memory is
// O(threads * kRows * N) instead of O(B * N * N), and blocks are fixed whatever the thread count.
static constexpr int64_t kRows = 64;

Indices knn(const Tensor& feat, int64_t k) {
  QLOSS_CHECK(feat.rank() == 3, "knn: features of shape ", feat.shape().str(), ", expected [B, N, D]");
  const int64_t B = feat.size(0), N = feat.size(1), D = feat.size(2);
  QLOSS_CHECK(k >= 1 && k <= N, "knn: k = ", k, " must be in [1, ", N, "] for ", N, " points");
  Indices out{Shape{B, N, k}, std::vector<int64_t>(size_t(B * N * k))};
  std::vector<float> sq(size_t(B * N));
  for (int64_t i = 0; i < B * N; ++i) {
    const float* f = feat.data() + i * D;
    float s = 0.0f;
    for (int64_t d = 0; d < D; ++d) s += f[d] * f[d];
    sq[size_t(i)] = s;
  }
  const int64_t blocks = (N + kRows - 1) / kRows;
  parallel_for(B * blocks, 1, [&](int64_t begin, int64_t end) {
    RowMatrix dist;
    std::vector<int32_t> order(static_cast<size_t>(k));
    std::vector<float> best(static_cast<size_t>(k));
    for (int64_t job = begin; job < end; ++job) {
      const int64_t b = job / blocks, i0 = (job % blocks) * kRows, rows = std::min(kRows, N - i0);
      Eigen::Map<const RowMatrix> F(feat.data() + b * N * D, N, D);
      dist.noalias() = F.middleRows(i0, rows) * F.transpose();  // (rows, N) dot products
      const float* sqb = sq.data() + b * N;
      for (int64_t r = 0; r < rows; ++r) {
        float* d = dist.data() + r * N;
        const float si = sqb[i0 + r];
        for (int64_t j = 0; j < N; ++j) d[j] = si - 2.0f * d[j] + sqb[j];
        // One pass keeping the k best so far sorted by (distance, index): a later point enters only
        // when strictly closer than the current k-th, so equal distances keep the lower index.
        int64_t held = 0;
        for (int64_t j0 = 0; j0 < N; j0 += 16) {
          const int64_t j1 = std::min(N, j0 + 16);
          if (held == k && j1 - j0 == 16) {  // screen 16 at a time: most blocks hold no closer point
            const float worst = best[size_t(k - 1)];
            int closer = 0;
            for (int t = 0; t < 16; ++t) closer += d[j0 + t] < worst;
            if (closer == 0) continue;
          }
          for (int64_t j = j0; j < j1; ++j) {
            const float dj = d[j];
            if (held == k && !(dj < best[size_t(k - 1)])) continue;
            int64_t at = held < k ? held++ : k - 1;
            while (at > 0 && dj < best[size_t(at - 1)]) {
              best[size_t(at)] = best[size_t(at - 1)];
              order[size_t(at)] = order[size_t(at - 1)];
              --at;
            }
            best[size_t(at)] = dj;
            order[size_t(at)] = int32_t(j);
          }
        }
        int64_t* o = out.data.data() + ((b * N) + i0 + r) * k;
        for (int64_t j = 0; j < k; ++j) o[j] = order[size_t(j)];
      }
    }
  });
  return out;
}

}  // namespace qloss
