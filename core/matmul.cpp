// matmul.cpp: the matmul op (batched, or with one rank-2 operand shared by all batches), forward
// next to backward, both through Gemm (gemm.h):
//
//   C = A B          dA = dC Bᵀ          dB = Aᵀ dC
//
// A shared operand's gradient sums the batches (Gemm's sum_batches). Below it, the product itself:
// gemm_plain, loops over the rows of C in which each element is one chain of fused multiply-adds,
// c_ij ← fma(a_ik, b_kj, c_ij) for k = 0 .. K − 1 in order; and Gemm::run, which hands the product
// to the tier's kernel: gemm_plain, or the fast tier's gemm_fast (core/fast/gemm_kernel.cpp).
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/autograd.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/kernels.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/profile.h"
#include "core/tree_sum.h"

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


// Row i of op(A) op(B) added into c (N values): the fma chain over k of every element, in order.
// Without trans_b a row of B is contiguous, so the k loop runs outside, over blocks of 256 columns
// of c (a block stays in the cache while the rows of B stream past); with trans_b a column of
// op(B) is contiguous, so each element's chain runs alone.
static void product_row(const Gemm& g, const float* a, const float* b, int64_t i, float* c) {
  const int64_t la = g.lda ? g.lda : (g.trans_a ? g.M : g.K), lb = g.ldb ? g.ldb : (g.trans_b ? g.K : g.N);
  auto a_ik = [&](int64_t k) { return g.trans_a ? a[k * la + i] : a[i * la + k]; };
  if (g.trans_b) {
    for (int64_t j = 0; j < g.N; ++j) {
      float s = c[j];
      for (int64_t k = 0; k < g.K; ++k) s = std::fma(a_ik(k), b[j * lb + k], s);
      c[j] = s;
    }
    return;
  }
  for (int64_t j0 = 0; j0 < g.N; j0 += 256) {
    const int64_t j1 = std::min(g.N, j0 + 256);
    for (int64_t k = 0; k < g.K; ++k) {
      const float x = a_ik(k);
      const float* row = b + k * lb;
      for (int64_t j = j0; j < j1; ++j) c[j] = std::fma(x, row[j], c[j]);
    }
  }
}

void gemm_plain(const Gemm& g, const float* A, const float* B, float* C) {
  if (g.M <= 0 || g.N <= 0) return;
  const ProductTimer timer;  // `qloss bench`'s thread-seconds in products (core/profile.h)
  const int64_t lc = g.ldc ? g.ldc : g.N;
  if (g.sum_batches && g.batches > 1 && g.K > 0) {  // every batch from zero, then the tree
    parallel_for(g.M, 1, [&](int64_t i0, int64_t i1) {
      std::vector<float> parts(size_t(g.batches * g.N));
      for (int64_t i = i0; i < i1; ++i) {
        std::fill(parts.begin(), parts.end(), 0.0f);
        for (int64_t b = 0; b < g.batches; ++b)
          product_row(g, A + b * g.stride_a, B + b * g.stride_b, i, parts.data() + b * g.N);
        tree_sum(parts.data(), g.batches, g.N);
        float* c = C + i * lc;
        for (int64_t j = 0; j < g.N; ++j) c[j] = g.accumulate ? c[j] + parts[size_t(j)] : parts[size_t(j)];
      }
    });
    return;
  }
  // One product per batch (with sum_batches, one batch or none to sum: the chain goes on in C).
  const int64_t outputs = g.sum_batches ? 1 : g.batches;
  parallel_for(outputs * g.M, 1, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t b = r / g.M, i = r % g.M;
      float* c = C + b * g.stride_c + i * lc;
      if (!g.accumulate) std::fill(c, c + g.N, 0.0f);
      const int64_t last = g.sum_batches ? g.batches : b + 1;
      for (int64_t bb = b; bb < last; ++bb) product_row(g, A + bb * g.stride_a, B + bb * g.stride_b, i, c);
    }
  });
}

void Gemm::run(const float* A, const float* B, float* C) const {
  if (plain_kernels()) return gemm_plain(*this, A, B, C);
  gemm_fast(*this, A, B, C);
}

}  // namespace qloss
