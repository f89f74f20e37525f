// layer_fixture.h: what the fused-op tests and the nn gradcheck table share — a conv + BN pair
// with random weights and statistics, and small tensor helpers.
#pragma once
#include <vector>

#include "core/rng.h"
#include "nn/batchnorm.h"
#include "nn/layers.h"

namespace qloss::test {

// to's affine and running statistics set to from's: two BNs that start as one.
inline void copy_bn(BatchNorm& to, const BatchNorm& from) {
  to.weight.values() = from.weight.values();
  to.bias.values() = from.bias.values();
  to.running_mean.values() = from.running_mean.values();
  to.running_var.values() = from.running_var.values();
}

// A conv + BN pair with random weights and BN affine (some γ negative: the max must then pick
// what the composition picks) and random running statistics.
struct Layer {
  Conv2d conv;
  BatchNorm2d bn;
  Layer(int64_t in, int64_t out, uint64_t seed) : conv(in, out, false), bn(out) {
    Rng rng(seed, 0);
    uniform_fill(conv.weight, 0.5f, rng);
    for (float& v : bn.weight.values()) v = rng.uniform(-1.5f, 1.5f);
    uniform_fill(bn.bias, 0.5f, rng);
    uniform_fill(bn.running_mean, 0.3f, rng);
    for (float& v : bn.running_var.values()) v = rng.uniform(0.5f, 2.0f);
  }
  void copy_from(const Layer& o) {
    conv.weight.values() = o.conv.weight.values();
    copy_bn(bn, o.bn);
  }
  void train(bool on) {
    conv.train(on);
    bn.train(on);
  }
};

// BN affine and running statistics drawn as Layer draws them, for a BatchNorm of the decoder.
inline void randomise_bn(BatchNorm& bn, Rng& rng) {
  for (float& v : bn.weight.values()) v = rng.uniform(-1.5f, 1.5f);
  uniform_fill(bn.bias, 0.5f, rng);
  uniform_fill(bn.running_mean, 0.3f, rng);
  for (float& v : bn.running_var.values()) v = rng.uniform(0.5f, 2.0f);
}

inline std::vector<float> normal_values(int64_t n, Rng& rng) {
  std::vector<float> v(static_cast<size_t>(n));
  for (float& x : v) x = rng.normal();
  return v;
}

inline Tensor as_tensor(const std::vector<float>& v, const Shape& s) { return Tensor::from(s, v); }

inline Tensor grad_of(const Tensor& t) { return Tensor::from(t.shape(), t.grad()); }

}  // namespace qloss::test
