// layers.cpp: Linear and pointwise convolutions (matmul + add; the fast tier: one op each,
// nn/fast/layers_fused.h), and the initialisation of a whole model (init_parameters).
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
#include "core/kernels.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/tree_sum.h"
#include "nn/batchnorm.h"
#include "nn/fast/layers_fused.h"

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

Tensor Linear::forward(const Tensor& x) const {
  QLOSS_CHECK(x.rank() == 2 && x.size(1) == weight.size(1), "Linear: input of shape ", x.shape().str(),
              " does not match weight ", weight.shape().str(), " (expected [batch, ", weight.size(1), "])");
  if (!plain_kernels()) return linear_fused(x, weight, bias);
  const Tensor y = matmul(x, transpose(weight, 0, 1));  // (B, in) (in, out)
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


// A pointwise conv is one product per sample: the (Cout, Cin) weight times the sample's (Cin, L)
// values, matmul with a shared left operand; the bias (Cout, 1) broadcast over the positions.
Tensor PointwiseConv::forward(const Tensor& x) const {
  const char* name = spatial_rank == 1 ? "Conv1d" : "Conv2d";
  QLOSS_CHECK(x.rank() == 2 + spatial_rank && x.size(1) == in_channels, name, ": input of shape ", x.shape().str(),
              " does not match weight ", weight.shape().str());
  const Shape s = x.shape();
  const Tensor x3 = spatial_rank == 1 ? x : reshape(x, {s[0], in_channels, s[2] * s[3]});  // (B, Cin, L)
  Tensor y;
  if (!plain_kernels()) {
    y = conv1x1_fused(x3, weight, bias, out_channels, in_channels);
  } else {
    y = matmul(reshape(weight, {out_channels, in_channels}), x3);  // (B, Cout, L)
    if (bias.defined()) y = add(y, reshape(bias, {out_channels, 1}));
  }
  return spatial_rank == 1 ? y : reshape(y, {s[0], out_channels, s[2], s[3]});
}

void init_parameters(Module& model, InitScheme scheme, Rng& rng) {
  for (auto& [name, m] : model.named_modules()) {
    m->reset_parameters(rng);
    if (scheme != InitScheme::Paper) continue;
    if (auto* conv = dynamic_cast<PointwiseConv*>(m)) {
      normal_fill(conv->weight, 0.0f, 0.02f, rng);
    } else if (auto* bn = dynamic_cast<BatchNorm*>(m)) {
      normal_fill(bn->weight, 1.0f, 0.02f, rng);
      std::fill(bn->bias.values().begin(), bn->bias.values().end(), 0.0f);
    }
  }
}

}  // namespace qloss
