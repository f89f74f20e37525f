// fast/layers_fused.cpp: Linear and the pointwise conv as one op each, the weight used in place
// by the product (no transposed copy, no broadcast add):
//
//   linear:  y = x Wᵀ + b,      dx = dy W,     dW = Σ_b dy_bᵀ x_b,   db = Σ dy
//   conv1x1: y_b = W x_b + b,   dx_b = Wᵀ dy_b, dW = Σ_b dy_b x_bᵀ,  db = Σ dy
//
// Plain counterparts: Linear::forward and PointwiseConv::forward in the plain tier (nn/layers.cpp:
// matmul, transpose, add); tests/nn/test_layers.cpp holds the two together.
#include "nn/fast/layers_fused.h"

#include <vector>

#include "core/autograd.h"
#include "core/gemm.h"
#include "core/parallel.h"
#include "core/tree_sum.h"

namespace qloss {

void add_channel_bias(float* y, const float* bias, int64_t B, int64_t C, int64_t L) {
  parallel_for(B * C, 16, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r)
      for (int64_t l = 0; l < L; ++l) y[r * L + l] += bias[r % C];
  });
}

void add_channel_sums(const float* g, float* sums, int64_t B, int64_t C, int64_t L, int64_t runs) {
  const int64_t shapes = B * runs, Lr = L / runs;
  parallel_for(C, 16, [&](int64_t c0, int64_t c1) {
    std::vector<float> parts(size_t(std::max<int64_t>(shapes, 1)));
    for (int64_t c = c0; c < c1; ++c) {
      for (int64_t j = 0; j < shapes; ++j) {
        const float* row = g + ((j / runs) * C + c) * L + (j % runs) * Lr;
        double s = 0.0;
        for (int64_t l = 0; l < Lr; ++l) s += row[l];
        parts[size_t(j)] = float(s);
      }
      tree_sum(parts.data(), shapes, 1);
      if (shapes > 0) sums[c] += parts[0];
    }
  });
}

// y (B, out) = x Wᵀ + bias with the (out, in) weight used in place (no transposed copy):
//   dx = dy W,   dW = dyᵀ x,   dbias = Σ_b dy_b
Tensor linear_fused(const Tensor& x, const Tensor& weight, const Tensor& bias) {
  const int64_t B = x.size(0), In = weight.size(1), Out = weight.size(0);
  Tensor y = empty_like_shape({B, Out});
  Gemm{.trans_b = true, .M = B, .N = Out, .K = In, .accumulate = false}.run(x.data(), weight.data(), y.data());
  if (bias.defined()) add_channel_bias(y.data(), bias.data(), B, Out, 1);  // y as (B, Out, 1)
  std::vector<Tensor> inputs{x, weight};
  if (bias.defined()) inputs.push_back(bias);
  record(y, Op::linear, inputs, [x, weight, bias, B, In, Out](TensorImpl& out) {
    const float* g = out.grad.data();
    if (float* gx = grad_or_null(x))
      Gemm{.M = B, .N = In, .K = Out}.run(g, weight.data(), gx);
    if (float* gw = grad_or_null(weight))  // the shapes' outer products dy_b x_bᵀ in the tree
      Gemm{.trans_a = true, .M = Out, .N = In, .K = 1, .batches = B, .stride_a = Out, .stride_b = In,
           .sum_batches = true}
          .run(g, x.data(), gw);
    if (float* gb = bias.defined() ? grad_or_null(bias) : nullptr) add_channel_sums(g, gb, B, Out, 1);
  });
  return y;
}

// y (B, Cout, L) = W x_b + bias with the (Cout, Cin) weight used in place: one op, no copies.
//   dx_b = Wᵀ dy_b,   dW = Σ_b dy_b x_bᵀ,   dbias = Σ_b Σ_l dy_b
Tensor conv1x1_fused(const Tensor& x, const Tensor& weight, const Tensor& bias, int64_t Cout, int64_t Cin) {
  const int64_t B = x.size(0), L = x.size(2);
  Tensor y = empty_like_shape({B, Cout, L});
  Gemm{.M = Cout, .N = L, .K = Cin, .batches = B, .stride_b = Cin * L, .stride_c = Cout * L, .accumulate = false}.run(
      weight.data(), x.data(), y.data());
  if (bias.defined()) add_channel_bias(y.data(), bias.data(), B, Cout, L);
  std::vector<Tensor> inputs{x, weight};
  if (bias.defined()) inputs.push_back(bias);
  record(y, Op::conv1x1, inputs, [x, weight, bias, B, L, Cout, Cin](TensorImpl& out) {
    const float* g = out.grad.data();
    if (float* gx = grad_or_null(x))
      Gemm{.trans_a = true, .M = Cin, .N = L, .K = Cout, .batches = B, .stride_b = Cout * L, .stride_c = Cin * L}.run(
          weight.data(), g, gx);
    if (float* gw = grad_or_null(weight))
      Gemm{.trans_b = true, .M = Cout, .N = Cin, .K = L, .batches = B, .stride_a = Cout * L, .stride_b = Cin * L,
           .sum_batches = true}
          .run(g, x.data(), gw);
    if (float* gb = bias.defined() ? grad_or_null(bias) : nullptr) add_channel_sums(g, gb, B, Cout, L);
  });
  return y;
}

}  // namespace qloss
