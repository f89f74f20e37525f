// dgcnn.cpp: EdgeConv composed from core ops, and the encoder.
#include "nn/dgcnn.h"

#include "core/error.h"
#include "core/ops.h"
#include "nn/knn.h"

namespace qloss {

// Composed exactly as the PyTorch reference: gather the neighbours, stack [f_i, f_j − f_i],
// permute to (B, 2D, N, k), conv, BN, LeakyReLU, max over k.
Tensor edge_conv(const Tensor& feat, const Indices& neighbours, const Conv2d& conv, BatchNorm& bn) {
  const int64_t B = feat.size(0), N = feat.size(1), D = feat.size(2), k = neighbours.shape[2];
  std::vector<int64_t> nbr(neighbours.data.size()), self(neighbours.data.size());
  for (size_t e = 0; e < nbr.size(); ++e) {
    const int64_t b = int64_t(e) / (N * k), i = (int64_t(e) / k) % N;
    nbr[e] = b * N + neighbours.data[e];
    self[e] = b * N + i;
  }
  const Tensor flat = reshape(feat, {B * N, D});
  const Tensor centre = index_select(flat, 0, self), others = index_select(flat, 0, nbr);  // (B N k, D)
  const Tensor edges = concat({centre, sub(others, centre)}, 1);                          // (B N k, 2D)
  const Tensor e4 = permute(reshape(edges, {B, N, k, 2 * D}), {0, 3, 1, 2});             // (B, 2D, N, k)
  const Tensor h = leaky_relu(bn.forward(conv.forward(e4)), 0.2f);                        // (B, C, N, k)
  return max(h, 3).values;                                                                // (B, C, N)
}

DGCNNEncoder::DGCNNEncoder(int64_t k_, std::array<int64_t, 4> widths, int64_t embedding) : k(k_) {
  int64_t in = 3, total = 0;
  for (int64_t w : widths) {
    convs.push_back(std::make_unique<Conv2d>(2 * in, w, false));
    bns.push_back(std::make_unique<BatchNorm2d>(w));
    in = w;
    total += w;
  }
  convs.push_back(std::make_unique<Conv2d>(total, embedding, false));
  bns.push_back(std::make_unique<BatchNorm2d>(embedding));
  for (size_t i = 0; i < convs.size(); ++i) register_module("conv" + std::to_string(i + 1), *convs[i]);
  for (size_t i = 0; i < bns.size(); ++i) register_module("bn" + std::to_string(i + 1), *bns[i]);
}

Tensor DGCNNEncoder::forward(const Tensor& x) {
  QLOSS_CHECK(x.rank() == 3 && x.size(2) == 3, "DGCNN encoder: input of shape ", x.shape().str(),
              ", expected [B, N, 3]");
  QLOSS_CHECK(x.size(1) >= k, "DGCNN encoder: ", x.size(1), " points are fewer than k = ", k);
  Tensor feat = x;
  std::vector<Tensor> layers;
  for (size_t l = 0; l < 4; ++l) {
    const Tensor h = edge_conv(feat, knn(feat, k), *convs[l], *bns[l]);  // (B, C, N)
    layers.push_back(h);
    feat = transpose(h, 1, 2);  // (B, N, C)
  }
  const Tensor cat = concat(layers, 1);  // (B, 320, N)
  const int64_t B = x.size(0), N = x.size(1);
  const Tensor y = leaky_relu(bns[4]->forward(convs[4]->forward(reshape(cat, {B, cat.size(1), N, 1}))), 0.2f);
  return reshape(max(y, 2).values, {B, y.size(1)});  // (B, embedding)
}

}  // namespace qloss
