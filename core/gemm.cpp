// gemm.cpp: the product of core/gemm.h in plain loops (gemm_plain), and Gemm::run, which hands it
// to the tier's kernel (core/kernels.h): gemm_plain, or the fast tier's gemm_fast
// (core/fast/gemm_kernel.cpp), whose bits are gemm_plain's.
//
//   c_ij ← fma(a_ik, b_kj, c_ij) for k = 0, 1, ..., K − 1 in order, from 0 or from C's old value
//
// With sum_batches and more than one batch, each batch's product is formed from zero and the
// batches are added in core/tree_sum.h's pairwise tree, then into C.
#include "core/gemm.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/kernels.h"
#include "core/parallel.h"
#include "core/profile.h"
#include "core/tree_sum.h"

namespace qloss {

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
