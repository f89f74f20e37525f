// matmul.cpp: matrix products through Eigen Maps, forward and backward.
//
//   C = A B          dA = dC Bᵀ          dB = Aᵀ dC
//
// Batched products run one product per batch; an operand of rank 2 is shared by all batches and
// its gradient sums the batches in order. Every product is cut into equal tiles of C of at most
// 128 x 256, fixed by the shape, one thread per tile, so the floating-point result does not depend
// on the thread count.
#include <Eigen/Core>

#include "core/autograd.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/ops.h"
#include "core/parallel.h"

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
  parallel_for(jobs, 1, [&](int64_t begin, int64_t end) {
    for (int64_t job = begin; job < end; ++job) {
      const int64_t tile = job % tiles, first = sum_batches ? 0 : job / tiles;
      const int64_t last = sum_batches ? batches : first + 1;
      const int64_t i0 = (tile / tn) * th, j0 = (tile % tn) * tw;
      const int64_t mi = std::min(th, M - i0), nj = std::min(tw, N - j0);
      if (mi <= 0 || nj <= 0) continue;  // rounding the width up can leave the last column of tiles empty
      for (int64_t b = first; b < last; ++b) {
        Map c(C + (sum_batches ? 0 : b * stride_c), M, N, Stride(lc));
        auto block = c.block(i0, j0, mi, nj);
        if (!accumulate && b == first) block.setZero();
        if (K <= 0) continue;
        const ConstMap a(A + b * stride_a, ra, ca, Stride(la)), bb(B + b * stride_b, rb, cb, Stride(lb));
        if (!trans_a && !trans_b)
          block.noalias() += a.middleRows(i0, mi) * bb.middleCols(j0, nj);
        else if (trans_a && !trans_b)
          block.noalias() += a.middleCols(i0, mi).transpose() * bb.middleCols(j0, nj);
        else if (!trans_a && trans_b)
          block.noalias() += a.middleRows(i0, mi) * bb.middleRows(j0, nj).transpose();
        else
          block.noalias() += a.middleCols(i0, mi).transpose() * bb.middleRows(j0, nj).transpose();
      }
    }
  });
}

Tensor matmul(const Tensor& a, const Tensor& b) {
  const Shape &sa = a.shape(), &sb = b.shape();
  QLOSS_CHECK((sa.rank == 2 || sa.rank == 3) && (sb.rank == 2 || sb.rank == 3), "matmul: shapes ", sa.str(),
              " and ", sb.str(), ": each operand must have rank 2 or 3");
  const int64_t ka = sa[sa.rank - 1], kb = sb[sb.rank - 2];
  QLOSS_CHECK(ka == kb, "matmul: shapes ", sa.str(), " and ", sb.str(), ": inner dimensions ", ka, " and ", kb,
              " differ");
  QLOSS_CHECK(!(sa.rank == 3 && sb.rank == 3) || sa[0] == sb[0], "matmul: shapes ", sa.str(), " and ", sb.str(),
              ": batch sizes differ");
  // (B, M, K) @ (K, N) is one (B*M, K) @ (K, N) product.
  const bool flatten = sa.rank == 3 && sb.rank == 2;
  const int64_t batches = (sa.rank == 3 && !flatten) || sb.rank == 3 ? (sa.rank == 3 ? sa[0] : sb[0]) : 1;
  const int64_t M = flatten ? sa[0] * sa[1] : sa[sa.rank - 2], K = ka, N = sb[sb.rank - 1];
  const bool shared_a = sa.rank == 2 && batches > 1;
  const bool shared_b = sb.rank == 2 && batches > 1;

  Shape out = sa.rank == 3 ? Shape{sa[0], sa[1], N} : (sb.rank == 3 ? Shape{batches, M, N} : Shape{M, N});
  Tensor y = empty_like_shape(out);
  Gemm fwd{.M = M, .N = N, .K = K, .batches = batches, .stride_a = shared_a ? 0 : M * K,
           .stride_b = shared_b ? 0 : K * N, .stride_c = M * N};
  fwd.run(a.data(), b.data(), y.data());

  record(y, "matmul", {a, b}, [a, b, M, N, K, batches, shared_a, shared_b](TensorImpl& out) {
    const float* g = out.grad.data();
    if (float* ga = grad_or_null(a)) {  // dA = dC Bᵀ
      Gemm d{.trans_b = true, .M = M, .N = K, .K = N, .batches = batches, .stride_a = M * N,
             .stride_b = shared_b ? 0 : K * N, .stride_c = shared_a ? 0 : M * K, .sum_batches = shared_a};
      d.run(g, b.data(), ga);
    }
    if (float* gb = grad_or_null(b)) {  // dB = Aᵀ dC
      Gemm d{.trans_a = true, .M = K, .N = N, .K = M, .batches = batches, .stride_a = shared_a ? 0 : M * K,
             .stride_b = M * N, .stride_c = shared_b ? 0 : K * N, .sum_batches = shared_b};
      d.run(a.data(), g, gb);
    }
  });
  return y;
}

}  // namespace qloss
