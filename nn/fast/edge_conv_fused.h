// fast/edge_conv_fused.h: the fast tier's two fused blocks of the DGCNN encoder, each one op with
// its own backward. Plain counterparts: EdgeConv::forward and EncoderHead::forward (nn/edge_conv.h)
// in the plain tier — gather, concat, conv, BatchNorm, LeakyReLU, max, each core's or nn's op.
//
// EdgeConv (Wang et al. 2019) on feat (B, N, D) with neighbours (B, N, k):
//   y_ijc = Σ_d W_cd [f_i, f_j − f_i]_d       1x1 conv on the edge feature, W = [W1 | W2] (C, 2D)
//   h_ic  = max over j of LeakyReLU(BN2d(y))  BN statistics over all B·N·k edges per channel
// Fused, exactly up to rounding: W [f_i, f_j − f_i] = (W1 − W2) f_i + W2 f_j, so the conv runs
// once per point — P = f (W1 − W2)ᵀ and Q = f W2ᵀ, (B N, C) each — and y_ij = P_i + Q_j is formed
// on the fly while computing the statistics and the max. No (B, 2D, N, k) tensor exists: the
// backward keeps P and Q and finds the argmax again, and k times fewer FLOPs go through the conv.
//
// The head: x (B, N, D) channels-last -> 1x1 conv (no bias) -> BN -> LeakyReLU -> max over the N
// points -> (B, C), keeping only the argmax and the conv output there (B·C values) for the
// backward. Its dy is sparse + per-channel constant + a term linear in y − μ = (x − x̄) Wᵀ, so dW
// and dx go through the D x D scatter matrix of the centred input (edge_conv.cpp): about a third of
// the composed backward's FLOPs when C ≫ D, exact up to rounding.
//
// Backward of both (BN training mode; g = dL/dh at the argmax, zero elsewhere, n values/channel):
//   dγ = Σ g x̂,  dβ = Σ g,  dy = γ rstd (g − Σg/n − x̂ Σ(g x̂)/n)   (eval mode: dy = γ rstd g)
// and for EdgeConv dP_i = Σ_j dy_ij, dQ_j = Σ_{i: j ∈ N(i)} dy_ij in closed form from per-point
// sums (no per-edge gradient is stored). edge_conv_fused.cpp holds each op's saved state, *_forward and
// *_backward side by side; tests/nn/test_fused.cpp checks them against the plain tier, which is
// checked against PyTorch.
#pragma once
#include "nn/batchnorm.h"
#include "nn/layers.h"

namespace qloss {

// Fused EdgeConv: feat (B, N, D), neighbours (B, N, k) -> (B, N, C), channels last. Updates bn's
// running statistics and counter in training, as bn.forward does.
Tensor edge_conv(const Tensor& feat, const Indices& neighbours, const Conv2d& conv, BatchNorm& bn, float slope);

// Fused head: x (B, N, D) -> max over points of LeakyReLU(BN(x Wᵀ)) -> (B, C); conv without bias.
Tensor conv_bn_lrelu_max(const Tensor& x, const Conv2d& conv, BatchNorm& bn, float slope);

}  // namespace qloss
