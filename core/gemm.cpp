// gemm.cpp: the matrix-product kernel (Gemm::run, through Eigen Maps) and its naive reference
// (gemm_reference), side by side; see gemm.h for the conventions.
//
// Gemm::run cuts C into equal tiles of at most 128 x 256, fixed by the shape, one thread per tile,
// so the floating-point result does not depend on the thread count. With sum_batches, each tile
// holds every batch's product from zero and adds them in core/tree_sum.h's tree, so a run of
// batches the tree splits off sums to the same bits as that run alone (data-parallel shards).
#include "core/gemm.h"

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "core/parallel.h"
#include "core/tree_sum.h"

namespace qloss {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Stride = Eigen::OuterStride<>;
using ConstMap = Eigen::Map<const RowMatrix, 0, Stride>;
using Map = Eigen::Map<RowMatrix, 0, Stride>;

static constexpr int64_t kTileRows = 128, kTileCols = 256;

void Gemm::run(const float* A, const float* B, float* C) const {
  if (M <= 0 || N <= 0) return;
  const int64_t ra = trans_a ? K : M, ca = trans_a ? M : K, rb = trans_b ? N : K, cb = trans_b ? K : N;
  const int64_t la = lda ? lda : ca, lb = ldb ? ldb : cb, lc = ldc ? ldc : N;
  const int64_t tm = (M + kTileRows - 1) / kTileRows, tn = (N + kTileCols - 1) / kTileCols;
  // Equal tiles for the shape (513 rows: 5 of 103, not 4 of 128 and one of 1), so that the threads
  // get equal work; widths a multiple of 16 floats. Set by (M, N) alone, never the thread count.
  const int64_t th = (M + tm - 1) / tm, tw = std::min(kTileCols, ((N + tn - 1) / tn + 15) / 16 * 16);
  const int64_t tiles = tm * tn, jobs = sum_batches ? tiles : tiles * batches;
  // One product of batch b into the mi x nj block `out` (which it adds to).
  auto product = [&](int64_t b, int64_t i0, int64_t j0, int64_t mi, int64_t nj, auto&& out) {
    const ConstMap a(A + b * stride_a, ra, ca, Stride(la)), bb(B + b * stride_b, rb, cb, Stride(lb));
    if (!trans_a && !trans_b)
      out.noalias() += a.middleRows(i0, mi) * bb.middleCols(j0, nj);
    else if (trans_a && !trans_b)
      out.noalias() += a.middleCols(i0, mi).transpose() * bb.middleCols(j0, nj);
    else if (!trans_a && trans_b)
      out.noalias() += a.middleRows(i0, mi) * bb.middleRows(j0, nj).transpose();
    else
      out.noalias() += a.middleCols(i0, mi).transpose() * bb.middleRows(j0, nj).transpose();
  };
  const bool tree = sum_batches && batches > 1 && K > 0;
  parallel_for(jobs, 1, [&](int64_t begin, int64_t end) {
    for (int64_t job = begin; job < end; ++job) {
      const int64_t tile = job % tiles, first = sum_batches ? 0 : job / tiles;
      const int64_t last = sum_batches ? batches : first + 1;
      const int64_t i0 = (tile / tn) * th, j0 = (tile % tn) * tw;
      const int64_t mi = std::min(th, M - i0), nj = std::min(tw, N - j0);
      if (mi <= 0 || nj <= 0) continue;  // rounding the width up can leave the last column of tiles empty
      if (tree) {  // each batch's product from zero, added in core/tree_sum.h's tree, then into C
        thread_local std::vector<float> parts;
        parts.assign(size_t(batches * mi * nj), 0.0f);
        for (int64_t b = 0; b < batches; ++b)
          product(b, i0, j0, mi, nj, Map(parts.data() + b * mi * nj, mi, nj, Stride(nj)));
        tree_sum(parts.data(), batches, mi * nj);
        auto block = Map(C, M, N, Stride(lc)).block(i0, j0, mi, nj);
        const Map total(parts.data(), mi, nj, Stride(nj));
        if (accumulate) block += total; else block = total;
        continue;
      }
      for (int64_t b = first; b < last; ++b) {
        Map c(C + (sum_batches ? 0 : b * stride_c), M, N, Stride(lc));
        auto block = c.block(i0, j0, mi, nj);
        if (!accumulate && b == first) block.setZero();
        if (K > 0) product(b, i0, j0, mi, nj, block);
      }
    }
  });
}

// C (+)= op(A) op(B), one element at a time: sum over k in order, in double, then one rounding.
void gemm_reference(const Gemm& g, const float* A, const float* B, float* C) {
  const int64_t ca = g.trans_a ? g.M : g.K, cb = g.trans_b ? g.K : g.N;
  const int64_t la = g.lda ? g.lda : ca, lb = g.ldb ? g.ldb : cb, lc = g.ldc ? g.ldc : g.N;
  for (int64_t b = 0; b < g.batches; ++b) {
    const float *a = A + b * g.stride_a, *bb = B + b * g.stride_b;
    float* c = C + (g.sum_batches ? 0 : b * g.stride_c);
    const bool overwrite = !g.accumulate && (!g.sum_batches || b == 0);
    for (int64_t i = 0; i < g.M; ++i)
      for (int64_t j = 0; j < g.N; ++j) {
        double acc = 0.0;
        for (int64_t k = 0; k < g.K; ++k)
          acc += double(g.trans_a ? a[k * la + i] : a[i * la + k]) * double(g.trans_b ? bb[j * lb + k] : bb[k * lb + j]);
        float& out = c[i * lc + j];
        out = overwrite ? float(acc) : float(double(out) + acc);
      }
  }
}

}  // namespace qloss
