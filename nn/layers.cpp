// layers.cpp: Linear and pointwise convolutions, composed from core ops (matmul, transpose, add).
//
// Default initialisation is PyTorch's: kaiming_uniform_(a = sqrt(5)) for the weight, which is
// U(-1/sqrt(fan_in), 1/sqrt(fan_in)), and the same bound for the bias. The numbers come from our
// Rng, so they follow PyTorch's distribution, not its exact values.
#include "nn/layers.h"

#include <cmath>

#include "core/error.h"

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

Tensor PointwiseConv::forward(const Tensor& x) const {
  const char* name = spatial_rank == 1 ? "Conv1d" : "Conv2d";
  QLOSS_CHECK(x.rank() == 2 + spatial_rank && x.size(1) == in_channels, name, ": input of shape ", x.shape().str(),
              " does not match weight ", weight.shape().str());
  const Shape s = x.shape();
  const int64_t positions = spatial_rank == 1 ? s[2] : s[2] * s[3];
  Tensor flat = spatial_rank == 1 ? x : reshape(x, {s[0], in_channels, positions});
  Tensor y = matmul(reshape(weight, {out_channels, in_channels}), flat);  // (B, Cout, positions)
  if (bias.defined()) y = add(y, reshape(bias, {out_channels, 1}));
  return spatial_rank == 1 ? y : reshape(y, {s[0], out_channels, s[2], s[3]});
}

}  // namespace qloss
