// layers.cpp: Linear (one op, linear) and pointwise convolutions (one op, conv1x1).
//
// Default initialisation is PyTorch's: kaiming_uniform_(a = sqrt(5)) for the weight, which is
// U(-1/sqrt(fan_in), 1/sqrt(fan_in)), and the same bound for the bias. The numbers come from our
// Rng, so they follow PyTorch's distribution, not its exact values.
#include "nn/layers.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/autograd.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/tree_sum.h"

namespace qloss {

void uniform_fill(Tensor& t, float bound, Rng& rng) {
  for (float& v : t.values()) v = rng.uniform(-bound, bound);
}

void normal_fill(Tensor& t, float mean, float std, Rng& rng) {
  for (float& v : t.values()) v = rng.normal(mean, std);
}

Linear::Linear(int64_t in_features, int64_t out_features, bool with_bias) {
  weight = register_parameter("weight", Tensor::zeros({out_features, in_features}));
  if (with_bias) bias = register_parameter("bias", Tensor::zeros({out_features}));
}

void Linear::reset_parameters(Rng& rng) {
  const float bound = 1.0f / std::sqrt(float(weight.size(1)));
  uniform_fill(weight, bound, rng);
  if (bias.defined()) uniform_fill(bias, bound, rng);
}

// y (B, out) = x Wᵀ + bias with the (out, in) weight used in place (no transposed copy):
//   dx = dy W,   dW = dyᵀ x,   dbias = Σ_b dy_b
// Its composition, matmul(x, transpose(W)) + bias, is the test oracle (tests/nn/test_layers.cpp).
static Tensor linear(const Tensor& x, const Tensor& weight, const Tensor& bias) {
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

Tensor Linear::forward(const Tensor& x) const {
  QLOSS_CHECK(x.rank() == 2 && x.size(1) == weight.size(1), "Linear: input of shape ", x.shape().str(),
              " does not match weight ", weight.shape().str(), " (expected [batch, ", weight.size(1), "])");
  return linear(x, weight, bias);
}

Tensor Linear::forward_composed(const Tensor& x) const {
  Tensor y = matmul(x, transpose(weight, 0, 1));
  return bias.defined() ? add(y, bias) : y;
}

PointwiseConv::PointwiseConv(int64_t cin, int64_t cout, bool with_bias, int rank)
    : in_channels(cin), out_channels(cout), spatial_rank(rank) {
  weight = register_parameter("weight", Tensor::zeros(rank == 1 ? Shape{cout, cin, 1} : Shape{cout, cin, 1, 1}));
  if (with_bias) bias = register_parameter("bias", Tensor::zeros({cout}));
}

void PointwiseConv::reset_parameters(Rng& rng) {
  const float bound = 1.0f / std::sqrt(float(in_channels));
  uniform_fill(weight, bound, rng);
  if (bias.defined()) uniform_fill(bias, bound, rng);
}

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

// y (B, Cout, L) = W x_b + bias with the (Cout, Cin) weight used in place: one op, no copies.
//   dx_b = Wᵀ dy_b,   dW = Σ_b dy_b x_bᵀ,   dbias = Σ_b Σ_l dy_b
static Tensor conv1x1(const Tensor& x, const Tensor& weight, const Tensor& bias, int64_t Cout, int64_t Cin) {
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

Tensor PointwiseConv::forward(const Tensor& x) const {
  const char* name = spatial_rank == 1 ? "Conv1d" : "Conv2d";
  QLOSS_CHECK(x.rank() == 2 + spatial_rank && x.size(1) == in_channels, name, ": input of shape ", x.shape().str(),
              " does not match weight ", weight.shape().str());
  if (spatial_rank == 1) return conv1x1(x, weight, bias, out_channels, in_channels);
  const Shape s = x.shape();
  const Tensor y = conv1x1(reshape(x, {s[0], in_channels, s[2] * s[3]}), weight, bias, out_channels, in_channels);
  return reshape(y, {s[0], out_channels, s[2], s[3]});
}

}  // namespace qloss
