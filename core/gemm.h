// gemm.h: the one matrix-product kernel — C (+)= op(A) op(B) on row-major float blocks.
//
// op(X) = Xᵀ when the flag is set; op(A) is M x K, op(B) is K x N, C is M x N. Each operand is
// stored row-major with a leading dimension (the distance between rows as stored; 0 = packed),
// so a block of a larger matrix (some columns of a weight, say) is used in place. Batched: operand
// b starts at X + b * stride_X (stride 0 shares it); with sum_batches C is one matrix receiving the
// sum over b: each batch's product from zero, added in core/tree_sum.h's pairwise tree. Each
// element of C is one chain of fused multiply-adds over k in order, from 0 (or C's old value when
// accumulating): a product over some rows or columns gives the same bits as those rows or columns
// of the whole product, at any thread count. Gemm::run computes it with the tier's kernel
// (core/kernels.h); the two give the same bits (tests/core/test_gemm.cpp).
#pragma once
#include <cstdint>

namespace qloss {

struct Gemm {
  bool trans_a = false, trans_b = false;
  int64_t M = 0, N = 0, K = 0;
  int64_t batches = 1, stride_a = 0, stride_b = 0, stride_c = 0;
  bool sum_batches = false;
  int64_t lda = 0, ldb = 0, ldc = 0;  // 0: packed (the stored row length)
  bool accumulate = true;             // false: C = product (C's old values are ignored)

  void run(const float* A, const float* B, float* C) const;
};

// The product as loops over rows of C, each element's fma chain in order (core/matmul.cpp).
void gemm_plain(const Gemm& g, const float* A, const float* B, float* C);
// The same bits by tiles, packed panels and a register-blocked micro-kernel (core/fast/gemm_kernel.cpp).
void gemm_fast(const Gemm& g, const float* A, const float* B, float* C);

}  // namespace qloss
