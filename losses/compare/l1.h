// l1.h: the L1 loss between input vertices and their matched reconstructed points.
//
//   e_t = Σ_k |x_tk − s_tk|   (k over x, y, z);  PaperSum: mean over b of Σ_t e_t; Mean: mean of e_t.
// The paper code's l1_loss (nitinagarwal/QuadricLoss, utils/losses.py) sums |x − y| over the three
// coordinates and, with its default average=True, averages over the points (per shape; train.py
// calls it with that default), i.e. Mean here; `qloss train --l1-reduction mean` selects it for
// this term alone. Unlike that code, which pairs points by their array index (train.py passes the
// raw reconstruction, before the Chamfer matching: meaningless for unordered sets), s_t is t's
// Chamfer match. Composed from sub, abs and sum.
#pragma once
#include "core/tensor.h"
#include "losses/targets.h"

namespace qloss {

Tensor l1_loss(const Tensor& S, const Tensor& X, Reduction reduction);

}  // namespace qloss
