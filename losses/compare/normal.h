// normal.h: the normal loss (Pixel2Mesh, Wang et al. ECCV 2018, as used in the quadric-loss code).
//
// For input vertex t with matched reconstructed point s_t, unit normal n_t and 1-ring neighbours
// x_j (input vertices):
//   e_t = Σ_j |⟨u_tj, n_t⟩|,  u_tj = (s_t − x_j) / |s_t − x_j|
//   PaperSum: loss = mean over b of Σ_t e_t (the paper code); Mean: mean of e_t.
// ∂|⟨u, n⟩|/∂s_t = sign(c) (n − c u) / |s_t − x_j| with c = ⟨u, n⟩. A pair with |s_t − x_j| below
// 1e-12 contributes 0 (the paper code divides by zero there and yields NaN).
#pragma once
#include "core/tensor.h"
#include "losses/targets.h"

namespace qloss {

// S (B, N, 3); X (B, N, 3) and normals (B, N, 3) are data -> e (B, N). Gradients flow to S.
Tensor normal_error(const Tensor& S, const Tensor& X, const Tensor& normals, const std::vector<MeshTopology>& meshes);

Tensor normal_loss(const Tensor& S, const Tensor& X, const Tensor& normals, const std::vector<MeshTopology>& meshes,
                   Reduction reduction);

}  // namespace qloss
