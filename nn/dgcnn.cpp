// dgcnn.cpp: the encoder — four fused EdgeConv layers on dynamic k-NN graphs and the fused head.
#include "nn/dgcnn.h"

#include "core/error.h"
#include "core/ops.h"
#include "core/profile.h"
#include "nn/edge_conv.h"
#include "nn/knn.h"

namespace qloss {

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
  Tensor feat = x;  // (B, N, D), channels last throughout
  std::vector<Tensor> layers;
  for (size_t l = 0; l < 4; ++l) {
    Indices graph;
    {
      StageTimer timer("knn");
      graph = knn(feat, k);
    }
    StageTimer timer("edge features");
    feat = edge_conv(feat, graph, *convs[l], *bns[l], 0.2f);  // (B, N, C)
    layers.push_back(feat);
  }
  StageTimer timer("encoder convs");
  return conv_bn_lrelu_max(concat(layers, 2), *convs[4], *bns[4], 0.2f);  // (B, embedding)
}

}  // namespace qloss
