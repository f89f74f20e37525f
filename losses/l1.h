// l1.h: the L1 loss between input vertices and their matched reconstructed points.
//
//   e_t = Σ_k |x_tk − s_tk|   (k over x, y, z);  PaperSum: mean over b of Σ_t e_t; Mean: mean of e_t.
// Unlike the paper code's l1_loss, which pairs points by their array index (meaningless for
// unordered sets), s_t is t's Chamfer match. Composed from sub, abs and sum.
#pragma once
#include "core/tensor.h"
#include "losses/targets.h"

namespace qloss {

Tensor l1_loss(const Tensor& S, const Tensor& X, Reduction reduction);

}  // namespace qloss
