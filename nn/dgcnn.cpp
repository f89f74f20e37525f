// dgcnn.cpp: the encoder — four EdgeConv layers on dynamic k-NN graphs, then the head.
#include "nn/dgcnn.h"

#include "core/error.h"
#include "core/ops.h"
#include "nn/edge_conv.h"
#include "nn/knn.h"

namespace qloss {

static int64_t total_width(const std::array<int64_t, 4>& widths) {
  return widths[0] + widths[1] + widths[2] + widths[3];
}

DGCNNEncoder::DGCNNEncoder(int64_t k_, std::array<int64_t, 4> widths, int64_t embedding)
    : k(k_), head(total_width(widths), embedding, 0.2f) {
  int64_t in = 3;
  for (int64_t w : widths) {
    edges.push_back(std::make_unique<EdgeConv>(in, w, 0.2f));
    in = w;
  }
  // The paper's order: conv1..conv5, then bn1..bn5.
  for (size_t i = 0; i < edges.size(); ++i) register_module("conv" + std::to_string(i + 1), edges[i]->conv);
  register_module("conv5", head.conv);
  for (size_t i = 0; i < edges.size(); ++i) register_module("bn" + std::to_string(i + 1), edges[i]->bn);
  register_module("bn5", head.bn);
}

Tensor DGCNNEncoder::forward(const Tensor& x) {
  QLOSS_CHECK(x.rank() == 3 && x.size(2) == 3, "DGCNN encoder: input of shape ", x.shape().str(),
              ", expected [B, N, 3]");
  QLOSS_CHECK(x.size(1) >= k, "DGCNN encoder: ", x.size(1), " points are fewer than k = ", k);
  Tensor feat = x;  // (B, N, D), channels last throughout
  std::vector<Tensor> layers;
  for (auto& edge : edges) {
    const Indices graph = knn(feat, k);  // (B, N, k), in this layer's input space
    feat = edge->forward(feat, graph);   // (B, N, C)
    layers.push_back(feat);
  }
  return head.forward(concat(layers, 2));  // (B, N, ΣC) -> (B, embedding)
}

}  // namespace qloss
