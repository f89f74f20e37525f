// layers.h: Linear and the pointwise (kernel size 1) convolutions, with PyTorch's names, shapes and
// default initialisation. Activations are core's ops (relu, leaky_relu, tanh in core/ops.h).
//
//   Linear:  x (B, in)        -> y = x Wᵀ + b       (B, out)      weight (out, in), bias (out)
//   Conv1d:  x (B, Cin, L)    -> y = W x + b        (B, Cout, L)  weight (Cout, Cin, 1)
//   Conv2d:  x (B, Cin, H, W) -> y = W x + b        (B, Cout, H, W) weight (Cout, Cin, 1, 1)
// A pointwise convolution is one matrix product per sample: the weight as a (Cout, Cin) matrix
// times the sample's (Cin, positions) matrix. Both are core's matmul and add, so their
// gradients are those ops' rules; the fast tier runs each as one op with the weight used in place
// (nn/fast/layers_fused.h).
#pragma once
#include "core/ops.h"
#include "nn/module.h"

namespace qloss {

class Linear : public Module {
 public:
  Linear(int64_t in_features, int64_t out_features, bool bias = true);
  Tensor forward(const Tensor& x) const;  // matmul(x, Wᵀ) + b (fast tier: linear_fused)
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

// Initialising a whole model, with PyTorch's defaults or the paper code's scheme.
//   Default: every module's reset_parameters() — Linear and convolutions kaiming-uniform
//            U(±1/sqrt(fan_in)) for weight and bias; BatchNorm weight 1, bias 0.
//   Paper:   as the quadric-loss code's weights_init: convolution weights N(0, 0.02); BatchNorm
//            weight N(1, 0.02), bias 0; convolution biases and Linear layers keep the defaults.
// Modules are visited in pre-order (state_dict order) drawing from one Rng, so a seed fixes the
// whole model.
enum class InitScheme { PyTorch, Paper };

void init_parameters(Module& model, InitScheme scheme, Rng& rng);

// Fill t with U(-bound, bound) from rng, in element order.
void uniform_fill(Tensor& t, float bound, Rng& rng);
// Fill t with N(mean, std) from rng, in element order.
void normal_fill(Tensor& t, float mean, float std, Rng& rng);

}  // namespace qloss
