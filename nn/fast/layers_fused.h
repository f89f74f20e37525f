// fast/layers_fused.h: Linear and the pointwise conv as one op each (nn/fast/layers_fused.cpp).
// Plain counterparts: Linear::forward, PointwiseConv::forward in the plain tier (nn/layers.h).
#pragma once
#include "core/tensor.h"

namespace qloss {

Tensor linear_fused(const Tensor& x, const Tensor& weight, const Tensor& bias);  // (B, in) -> (B, out)
// x (B, Cin, L), weight (Cout, Cin, ...) -> (B, Cout, L)
Tensor conv1x1_fused(const Tensor& x, const Tensor& weight, const Tensor& bias, int64_t Cout, int64_t Cin);

// For (B, C, L) channel-first data: y[b, c, l] += bias[c], and sums[c] += Σ_{b, l} g[b, c, l] —
// the bias of a pointwise conv, forward and backward. The sum is one float per shape (Σ over l in
// double, in order, rounded once) added in core/tree_sum.h's tree; with runs > 1 the L axis holds
// `runs` equal runs, one per shape (the decoder's (1, C, B M) with runs = B).
void add_channel_bias(float* y, const float* bias, int64_t B, int64_t C, int64_t L);
void add_channel_sums(const float* g, float* sums, int64_t B, int64_t C, int64_t L, int64_t runs = 1);

}  // namespace qloss
