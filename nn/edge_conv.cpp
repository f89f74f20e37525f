// edge_conv.cpp: EdgeConv and the encoder's head as the PyTorch model writes them (nn/edge_conv.h),
// from core's ops and nn's layers; in the fast tier each is one fused op (nn/fast/edge_conv_fused.h).
#include "nn/edge_conv.h"

#include <vector>

#include "core/kernels.h"
#include "core/ops.h"
#include "core/profile.h"
#include "nn/fast/edge_conv_fused.h"

namespace qloss {

// feat (B, N, D) -> gather each point and its k neighbours as rows of (B N k, D) -> edge features
// [f_i, f_j − f_i] (B N k, 2D) -> as the image (B, 2D, N, k) -> conv, BN, LeakyReLU (B, C, N, k)
// -> max over the k neighbours (B, C, N) -> channels last (B, N, C).
Tensor edge_conv_plain(const Tensor& feat, const Indices& neighbours, const Conv2d& conv, BatchNorm& bn, float slope) {
  KernelsScope plain(Kernels::plain);  // its layers too
  const int64_t B = feat.size(0), N = feat.size(1), D = feat.size(2), k = neighbours.shape[2];
  std::vector<int64_t> self(neighbours.data.size()), other(neighbours.data.size());  // rows of (B N, D)
  for (size_t e = 0; e < other.size(); ++e) {
    const int64_t b = int64_t(e) / (N * k), i = (int64_t(e) / k) % N;
    self[e] = b * N + i;
    other[e] = b * N + neighbours.data[e];
  }
  const Tensor rows = reshape(feat, {B * N, D});
  const Tensor fi = index_select(rows, 0, self), fj = index_select(rows, 0, other);  // (B N k, D)
  const Tensor edges = concat({fi, sub(fj, fi)}, 1);                                  // (B N k, 2D)
  const Tensor image = permute(reshape(edges, {B, N, k, 2 * D}), {0, 3, 1, 2});      // (B, 2D, N, k)
  const Tensor h = leaky_relu(bn.forward(conv.forward(image)), slope);                // (B, C, N, k)
  return transpose(max(h, 3).values, 1, 2);                                           // (B, N, C)
}

// x (B, N, D) -> as the image (B, D, N, 1) -> conv, BN, LeakyReLU (B, C, N, 1) -> max over points.
Tensor encoder_head_plain(const Tensor& x, const Conv2d& conv, BatchNorm& bn, float slope) {
  KernelsScope plain(Kernels::plain);
  const int64_t B = x.size(0), N = x.size(1), D = x.size(2);
  const Tensor y = leaky_relu(bn.forward(conv.forward(reshape(transpose(x, 1, 2), {B, D, N, 1}))), slope);
  return reshape(max(y, 2).values, {B, y.size(1)});
}

Tensor EdgeConv::forward(const Tensor& feat, const Indices& neighbours) {
  if (plain_kernels()) {
    StageTimer timer("edge features");  // `qloss bench`'s stage (core/profile.h)
    return edge_conv_plain(feat, neighbours, conv, bn, slope);
  }
  return edge_conv(feat, neighbours, conv, bn, slope);
}

Tensor EncoderHead::forward(const Tensor& x) {
  if (plain_kernels()) return encoder_head_plain(x, conv, bn, slope);
  return conv_bn_lrelu_max(x, conv, bn, slope);
}

}  // namespace qloss
