// dgcnn.h: the DGCNN encoder without the spatial transformer (Wang et al., "Dynamic Graph CNN for
// Learning on Point Clouds", TOG 2019), as in the quadric-loss paper's model.
//
// x (B, N, 3) -> four EdgeConv layers (nn/edge_conv.h), each on a k-NN graph recomputed in its
// input's feature space, features channels last, of widths C = 64, 64, 64, 128 (paper); then concat
// (B, N, 320) -> the head: 1x1 conv to 1024 + BN + LeakyReLU_0.2, max over points -> (B, 1024).
// Names as the paper code: conv1..conv5, bn1..bn5.
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "nn/edge_conv.h"

namespace qloss {

class DGCNNEncoder : public Module {
 public:
  DGCNNEncoder(int64_t k, std::array<int64_t, 4> widths, int64_t embedding);
  Tensor forward(const Tensor& x);  // (B, N, 3) -> (B, embedding)

  int64_t k;
  std::vector<std::unique_ptr<EdgeConv>> edges;  // conv1..conv4, bn1..bn4
  EncoderHead head;                             // conv5, bn5
};

}  // namespace qloss
