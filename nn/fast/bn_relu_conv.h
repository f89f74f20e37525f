// fast/bn_relu_conv.h: one hidden layer of an AtlasNet patch MLP as a single op (the fast tier),
//   y = conv(ReLU(BN(x)))      x (B, Cin, L) -> y (B, Cout, L), conv a 1x1 Conv1d,
// that keeps only its input x for the backward and recomputes a = ReLU(BN(x)) there (an
// elementwise pass) instead of storing BN's and ReLU's outputs: a decoder layer then costs one
// stored tensor instead of three. Backward (BN in training mode, n = B·L values per channel):
//   dW = Σ dy aᵀ,  dbias = Σ dy,  da = Wᵀ dy,  dz = da · [a > 0],
//   dγ = Σ dz x̂,  dβ = Σ dz,  dx = γ rstd (dz − Σdz/n − x̂ Σ(dz x̂)/n)   (eval: dx = γ rstd dz).
// bn_relu_conv.cpp holds bn_relu_conv_forward and bn_relu_conv_backward side by side; BN's
// statistics, running update and dx are bn_kernels.h's. Plain counterpart: conv.forward(relu(
// bn.forward(x))) in the plain tier (nn/atlasnet.cpp, PointGenCon::forward), which
// tests/nn/test_fused.cpp holds it to.
#pragma once
#include "nn/batchnorm.h"
#include "nn/fast/bn_kernels.h"
#include "nn/layers.h"

namespace qloss {

// The fused op. Updates bn's running statistics and counter in training, as bn.forward does.
// runs > 1 (B = 1): the L axis holds `runs` equal runs, one per shape — the decoder's (1, C, B M)
// with runs = B — and the products and batch sums are formed per shape (nn/fast/bn_kernels.h).
Tensor bn_relu_conv(const Tensor& x, BatchNorm& bn, const Conv1d& conv, int64_t runs = 1);

// The op's two halves on bare buffers, for a fused op that contains this layer (patch_front,
// nn/atlasnet.h). x (B, C, L) with `runs` runs per row as above; W (Cout, C).
struct BnReluConvShape {
  int64_t B, C, L, Cout, runs;
};
// y (B, Cout, L) = W ReLU(BN(x)) + bias (bias may be null); returns the BN terms the backward needs.
BnTerms bn_relu_conv_forward(const BnReluConvShape& shape, const float* x, const BnLayer& bn, const float* W,
                             const float* bias, float* y);
// From g = dL/dy: every gradient pointer accumulates and may be null.
void bn_relu_conv_backward(const BnReluConvShape& s, const BnTerms& t, const float* x, const float* W,
                           const float* gamma, const float* g, float* gx, float* gw, float* gbias, float* ggamma,
                           float* gbeta);

}  // namespace qloss
