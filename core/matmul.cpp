// matmul.cpp: the matmul op (batched, or with one rank-2 operand shared by all batches), forward
// next to backward, both through Gemm (gemm.h):
//
//   C = A B          dA = dC Bᵀ          dB = Aᵀ dC
//
// A shared operand's gradient sums the batches in order (Gemm's sum_batches).
#include "core/autograd.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/ops.h"

namespace qloss {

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

  record(y, Op::matmul, {a, b}, [a, b, M, N, K, batches, shared_a, shared_b](TensorImpl& out) {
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
