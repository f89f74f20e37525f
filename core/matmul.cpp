// matmul.cpp: matrix products through Eigen Maps, forward and backward.
//
//   C = A B          dA = dC Bᵀ          dB = Aᵀ dC
//
// Batched products run one product per batch; an operand of rank 2 is shared by all batches and
// its gradient sums the batches in order. Every product is cut into fixed 64 x 256 tiles of C, one
// thread per tile, so the floating-point result does not depend on the thread count.
#include <Eigen/Core>

#include "core/autograd.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/parallel.h"

namespace qloss {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const RowMatrix>;
using Map = Eigen::Map<RowMatrix>;

static constexpr int64_t kTileRows = 64, kTileCols = 256;

// A batch of products C_b += op(A_b) op(B_b), with op(X) = Xᵀ when the flag is set; A_b is M x K
// after op, B_b is K x N after op, C_b is M x N. Operand b starts at X + b * stride_X (a stride of 0
// shares the operand). With sum_batches, C is one matrix that receives the sum over b in order.
struct Gemm {
  bool trans_a = false, trans_b = false;
  int64_t M = 0, N = 0, K = 0, batches = 1;
  int64_t stride_a = 0, stride_b = 0, stride_c = 0;
  bool sum_batches = false;

  void run(const float* A, const float* B, float* C) const {
    const int64_t tm = (M + kTileRows - 1) / kTileRows, tn = (N + kTileCols - 1) / kTileCols;
    const int64_t tiles = tm * tn, jobs = sum_batches ? tiles : tiles * batches;
    parallel_for(jobs, 1, [&](int64_t begin, int64_t end) {
      for (int64_t job = begin; job < end; ++job) {
        const int64_t tile = job % tiles, first = sum_batches ? 0 : job / tiles;
        const int64_t last = sum_batches ? batches : first + 1;
        const int64_t i0 = (tile / tn) * kTileRows, j0 = (tile % tn) * kTileCols;
        const int64_t mi = std::min(kTileRows, M - i0), nj = std::min(kTileCols, N - j0);
        for (int64_t b = first; b < last; ++b) {
          Map c(C + (sum_batches ? 0 : b * stride_c), M, N);
          const float *a = A + b * stride_a, *bb = B + b * stride_b;
          auto block = c.block(i0, j0, mi, nj);
          if (!trans_a && !trans_b)
            block.noalias() += ConstMap(a, M, K).middleRows(i0, mi) * ConstMap(bb, K, N).middleCols(j0, nj);
          else if (trans_a && !trans_b)
            block.noalias() += ConstMap(a, K, M).middleCols(i0, mi).transpose() * ConstMap(bb, K, N).middleCols(j0, nj);
          else if (!trans_a && trans_b)
            block.noalias() += ConstMap(a, M, K).middleRows(i0, mi) * ConstMap(bb, N, K).middleRows(j0, nj).transpose();
          else
            block.noalias() += ConstMap(a, K, M).middleCols(i0, mi).transpose() * ConstMap(bb, N, K).middleRows(j0, nj).transpose();
        }
      }
    });
  }
};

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
  Gemm fwd{false, false, M, N, K, batches, shared_a ? 0 : M * K, shared_b ? 0 : K * N, M * N, false};
  fwd.run(a.data(), b.data(), y.data());

  record(y, "matmul", {a, b}, [a, b, M, N, K, batches, shared_a, shared_b](TensorImpl& out) {
    const float* g = out.grad.data();
    if (float* ga = grad_or_null(a)) {  // dA = dC Bᵀ
      Gemm d{false, true, M, K, N, batches, M * N, shared_b ? 0 : K * N, shared_a ? 0 : M * K, shared_a};
      d.run(g, b.data(), ga);
    }
    if (float* gb = grad_or_null(b)) {  // dB = Aᵀ dC
      Gemm d{true, false, K, N, M, batches, shared_a ? 0 : M * K, M * N, shared_b ? 0 : K * N, shared_b};
      d.run(a.data(), g, gb);
    }
  });
  return y;
}

}  // namespace qloss
