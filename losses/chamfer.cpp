// chamfer.cpp: blocked exact nearest-neighbour search and the Chamfer distance built on it.
#include "losses/chamfer.h"

#include <limits>

#include "core/error.h"
#include "core/ops.h"
#include "core/parallel.h"

namespace qloss {

// Query points are taken kBlock at a time so the inner loop over them vectorises; every block
// scans all of Q once. One thread per (batch, block): each index is written by one thread.
static constexpr int64_t kBlock = 16;

Indices nearest_neighbours(const Tensor& P, const Tensor& Q) {
  QLOSS_CHECK(P.rank() == 3 && P.size(2) == 3, "nearest_neighbours: points of shape ", P.shape().str(),
              ", expected [B, N, 3]");
  check_point_tensor(Q, P.size(0), Q.rank() == 3 ? Q.size(1) : -1, 3, "nearest_neighbours: the second set");
  const int64_t B = P.size(0), N = P.size(1), M = Q.size(1);
  QLOSS_CHECK(M > 0, "nearest_neighbours: the second point set is empty");
  Indices out{Shape{B, N}, std::vector<int64_t>(size_t(B * N))};
  const int64_t blocks = (N + kBlock - 1) / kBlock;
  const float *p = P.data(), *q = Q.data();
  parallel_for(B * blocks, 1, [&](int64_t begin, int64_t end) {
    for (int64_t job = begin; job < end; ++job) {
      const int64_t b = job / blocks, i0 = (job % blocks) * kBlock, n = std::min(kBlock, N - i0);
      float px[kBlock], py[kBlock], pz[kBlock], best[kBlock];
      int32_t arg[kBlock];
      for (int64_t t = 0; t < kBlock; ++t) {
        const float* pt = p + (b * N + i0 + std::min(t, n - 1)) * 3;  // pad a short block with its last point
        px[t] = pt[0], py[t] = pt[1], pz[t] = pt[2];
        best[t] = std::numeric_limits<float>::infinity();
        arg[t] = 0;
      }
      const float* qb = q + b * M * 3;
      for (int32_t j = 0; j < int32_t(M); ++j) {
        const float qx = qb[j * 3], qy = qb[j * 3 + 1], qz = qb[j * 3 + 2];
        for (int64_t t = 0; t < kBlock; ++t) {  // branch-free, so it vectorises across the block
          const float dx = px[t] - qx, dy = py[t] - qy, dz = pz[t] - qz;
          const float d = dx * dx + dy * dy + dz * dz;
          const bool closer = d < best[t];  // strict: ties keep the lowest j
          best[t] = closer ? d : best[t];
          arg[t] = closer ? j : arg[t];
        }
      }
      for (int64_t t = 0; t < n; ++t) out.data[size_t(b * N + i0 + t)] = arg[t];
    }
  });
  return out;
}

Tensor matched_points(const Tensor& Y, const Indices& index) {
  const int64_t B = Y.size(0), M = Y.size(1), N = index.shape[1];
  std::vector<int64_t> flat(index.data.size());
  for (size_t k = 0; k < flat.size(); ++k) flat[k] = int64_t(k / size_t(N)) * M + index.data[k];
  return reshape(index_select(reshape(Y, {B * M, 3}), 0, flat), {B, N, 3});
}

ChamferResult chamfer(const Tensor& X, const Tensor& Y, Reduction reduction) {
  QLOSS_CHECK(X.rank() == 3 && X.size(2) == 3, "chamfer: input points of shape ", X.shape().str(),
              ", expected [B, N, 3]");
  QLOSS_CHECK(Y.rank() == 3 && Y.size(2) == 3, "chamfer: reconstruction of shape ", Y.shape().str(),
              ", expected [B, M, 3]");
  QLOSS_CHECK(X.size(0) == Y.size(0), "chamfer: batch sizes differ: input ", X.shape().str(), ", reconstruction ",
              Y.shape().str());
  QLOSS_CHECK(X.size(0) > 0 && X.size(1) > 0 && Y.size(1) > 0, "chamfer: empty point set: input ", X.shape().str(),
              ", reconstruction ", Y.shape().str());
  ChamferResult r;
  r.x_to_y = nearest_neighbours(X, Y);
  r.y_to_x = nearest_neighbours(Y, X);
  r.dist_x = sum(square(sub(X, matched_points(Y, r.x_to_y))), 2);
  r.dist_y = sum(square(sub(Y, matched_points(X, r.y_to_x))), 2);
  r.loss = add(reduce_points(r.dist_x, reduction), reduce_points(r.dist_y, reduction));
  return r;
}

}  // namespace qloss
