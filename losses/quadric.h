// quadric.h: the quadric loss (Agarwal, Yoon, Gopi, BMVC 2019, eq. 3).
//
// Q_t = Σ over faces f incident to input vertex t of p_f p_fᵀ, p_f = [n̂_f, −n̂_f·v] the unit plane
// of f (geometry/quadrics.h). With s_t the reconstructed point matched to t (its Chamfer nearest
// output point) and v = [s_t, 1]:
//   e_t = vᵀ Q_t v = Σ_f (n̂_f·s_t − n̂_f·v)²   the sum of squared distances of s_t to t's planes
//   PaperSum: loss = mean over b of Σ_t e_t (the paper code, average=False); Mean: mean of e_t.
// It penalises leaving the planes only, so it keeps edges and corners sharp; alone it lets points
// slide along the planes, hence it is used together with Chamfer.
#pragma once
#include "core/tensor.h"
#include "losses/targets.h"

namespace qloss {

// S (B, N, 3), Q (B, N, 16) -> e (B, N), e_t = [s_t, 1] Q_t [s_t, 1]ᵀ accumulated in double.
// ∂e_t/∂s_t = ((Q_t + Q_tᵀ) v)[0:3]. Gradients flow to S only (Q is data and must not require grad).
Tensor quadric_error(const Tensor& S, const Tensor& Q);

Tensor quadric_loss(const Tensor& S, const Tensor& Q, Reduction reduction);

}  // namespace qloss
