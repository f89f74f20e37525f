// edge_conv.h: the blocks of the DGCNN encoder (Wang et al. 2019), EdgeConv and the head.
//
// EdgeConv on features f (B, N, D) with each point's k neighbours j ∈ N(i) (nn/knn.h):
//   e_ij = [f_i, f_j − f_i]                        the edge feature, 2D channels
//   y_ij = W e_ij                                  1x1 conv, W (C, 2D), no bias
//   h_i  = max over j of LeakyReLU(BN2d(y_ij))     BN statistics over all B·N·k edges per channel
// The head on x (B, N, D): max over the N points of LeakyReLU(BN(W x_i)) -> (B, C).
// edge_conv.cpp writes both as the PyTorch model does, from core's ops and nn's layers — their
// gradients are those ops' rules. In the fast tier each is one fused op instead
// (nn/fast/edge_conv_fused.h: no (B, 2D, N, k) edge tensor, a closed-form backward).
#pragma once
#include "nn/batchnorm.h"
#include "nn/layers.h"

namespace qloss {

// The plain layers (edge_conv.cpp), whatever the tier: feat (B, N, D), neighbours (B, N, k) ->
// (B, N, C); x (B, N, D) -> (B, C). Each updates bn's running statistics in training.
Tensor edge_conv_plain(const Tensor& feat, const Indices& neighbours, const Conv2d& conv, BatchNorm& bn, float slope);
Tensor encoder_head_plain(const Tensor& x, const Conv2d& conv, BatchNorm& bn, float slope);

// The two blocks own their conv and BN. Not Modules of their own: the encoder registers conv and
// bn under the paper's names (conv1, bn1, ...), so the state_dict is the PyTorch model's.
struct EdgeConv {
  EdgeConv(int64_t in, int64_t out, float slope_) : conv(2 * in, out, false), bn(out), slope(slope_) {}
  // feat (B, N, in), neighbours (B, N, k) -> (B, N, out)
  Tensor forward(const Tensor& feat, const Indices& neighbours);

  Conv2d conv;  // (out, 2 in, 1, 1), no bias
  BatchNorm2d bn;
  float slope;
};

struct EncoderHead {
  EncoderHead(int64_t in, int64_t out, float slope_) : conv(in, out, false), bn(out), slope(slope_) {}
  Tensor forward(const Tensor& x);  // (B, N, in) -> (B, out)

  Conv2d conv;  // (out, in, 1, 1), no bias
  BatchNorm2d bn;
  float slope;
};

}  // namespace qloss
