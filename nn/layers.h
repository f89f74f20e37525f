// layers.h: Linear and the pointwise (kernel size 1) convolutions, with PyTorch's names, shapes and
// default initialisation. Activations are core's ops (relu, leaky_relu, tanh in core/ops.h).
//
//   Linear:  x (B, in)        -> y = x Wᵀ + b       (B, out)      weight (out, in), bias (out)
//   Conv1d:  x (B, Cin, L)    -> y = W x + b        (B, Cout, L)  weight (Cout, Cin, 1)
//   Conv2d:  x (B, Cin, H, W) -> y = W x + b        (B, Cout, H, W) weight (Cout, Cin, 1, 1)
// A pointwise convolution is one matrix product per sample: the weight as a (Cout, Cin) matrix
// times the sample's (Cin, positions) matrix. Each layer is one op (linear, conv1x1 in layers.cpp)
// whose backward is the matmul's and the bias's: dx = Wᵀ dy, dW = Σ dy xᵀ, dbias = Σ dy.
#pragma once
#include "core/ops.h"
#include "nn/module.h"

namespace qloss {

class Linear : public Module {
 public:
  Linear(int64_t in_features, int64_t out_features, bool bias = true);
  Tensor forward(const Tensor& x) const;           // one op: the weight used in place
  Tensor forward_composed(const Tensor& x) const;  // matmul(x, Wᵀ) + b: forward's test oracle
  void reset_parameters(Rng& rng) override;

  Tensor weight, bias;  // bias undefined when built without one
};

// Kernel-size-1 convolution over `spatial_rank` (1 or 2) trailing dimensions.
class PointwiseConv : public Module {
 public:
  PointwiseConv(int64_t in_channels, int64_t out_channels, bool bias, int spatial_rank);
  Tensor forward(const Tensor& x) const;
  void reset_parameters(Rng& rng) override;

  Tensor weight, bias;
  int64_t in_channels, out_channels;
  int spatial_rank;
};

class Conv1d : public PointwiseConv {
 public:
  Conv1d(int64_t in_channels, int64_t out_channels, bool bias = true)
      : PointwiseConv(in_channels, out_channels, bias, 1) {}
};

class Conv2d : public PointwiseConv {
 public:
  Conv2d(int64_t in_channels, int64_t out_channels, bool bias = true)
      : PointwiseConv(in_channels, out_channels, bias, 2) {}
};

// For (B, C, L) channel-first data: y[b, c, l] += bias[c], and sums[c] += Σ_{b, l} g[b, c, l] —
// the bias of a pointwise conv, forward and backward. The sum is one float per shape (Σ over l in
// double, in order, rounded once) added in core/tree_sum.h's tree; with runs > 1 the L axis holds
// `runs` equal runs, one per shape (the decoder's (1, C, B M) with runs = B).
void add_channel_bias(float* y, const float* bias, int64_t B, int64_t C, int64_t L);
void add_channel_sums(const float* g, float* sums, int64_t B, int64_t C, int64_t L, int64_t runs = 1);

// Fill t with U(-bound, bound) from rng, in element order.
void uniform_fill(Tensor& t, float bound, Rng& rng);
// Fill t with N(mean, std) from rng, in element order.
void normal_fill(Tensor& t, float mean, float std, Rng& rng);

}  // namespace qloss
