// batchnorm.h: BatchNorm1d and BatchNorm2d (Ioffe & Szegedy 2015) with PyTorch's semantics.
//
// x is (B, C), (B, C, L) or (B, C, H, W); statistics are per channel c over the n = B * L (or
// B * H * W) values of that channel. One op (batch_norm) rather than a composition of ~10
// elementwise ops: μ, σ², x̂ and the rule for ∂x are then in one readable place, with their formulas
// (batchnorm.cpp). The fast tier's batch_norm_fused (nn/fast/batch_norm_fused.h) computes the same
// with per-shape sums that shard over MPI ranks.
#pragma once
#include "nn/module.h"

namespace qloss {

// Normalise x per channel; in training mode also updates running_mean / running_var in place
// (no num_batches_tracked here: BatchNorm::forward counts). Gradients flow to x, weight and bias.
Tensor batch_norm(const Tensor& x, const Tensor& weight, const Tensor& bias, Tensor& running_mean,
                  Tensor& running_var, bool training, float momentum, float eps);

class BatchNorm : public Module {
 public:
  BatchNorm(int64_t channels, int spatial_rank, float eps = 1e-5f, float momentum = 0.1f);
  Tensor forward(const Tensor& x);  // batch_norm (fast tier: batch_norm_fused) with this layer's state; counts training batches
  void reset_parameters(Rng& rng) override;

  Tensor weight, bias, running_mean, running_var;
  int64_t num_batches_tracked = 0;
  int64_t channels;
  int spatial_rank;  // 0 or 1 for BatchNorm1d ((B, C) or (B, C, L)), 2 for BatchNorm2d
  float eps, momentum;
};

class BatchNorm1d : public BatchNorm {
 public:
  explicit BatchNorm1d(int64_t channels) : BatchNorm(channels, 1) {}
};

class BatchNorm2d : public BatchNorm {
 public:
  explicit BatchNorm2d(int64_t channels) : BatchNorm(channels, 2) {}
};

}  // namespace qloss
