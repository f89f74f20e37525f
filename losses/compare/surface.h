// surface.h: the surface loss (point-to-triangle, Yu et al. 2018 as used in the quadric-loss code).
//
// For input vertex t with matched reconstructed point s_t:
//   e_t = min over faces f incident to t of dist²(s_t, triangle f)   (triangles of the input mesh)
//   PaperSum: loss = mean over b of Σ_t e_t; Mean: mean of e_t.
// dist² to a triangle is the squared distance to its closest point c (geometry/point_triangle.h,
// all Voronoi regions); its gradient is 2 (s_t − c) in every region, with the minimising face held
// fixed (ties -> the lowest face in t's sorted list). Only t's real faces are used; the paper code
// (nitinagarwal/QuadricLoss, utils/pc_utils.py, get_face_coordinates) pads every vertex's face list
// to K_max = 271 with the fixed triangle (10, 12, 13), (16, 17, 18), (20, 21, 22), far outside the
// unit sphere, which is never the minimum: the same value.
#pragma once
#include "core/tensor.h"
#include "losses/targets.h"

namespace qloss {

// S (B, N, 3) matched points; X (B, N, 3) input vertices (triangle corners, data); meshes: B
// topologies over N vertices -> e (B, N). Gradients flow to S.
Tensor surface_error(const Tensor& S, const Tensor& X, const std::vector<MeshTopology>& meshes);

Tensor surface_loss(const Tensor& S, const Tensor& X, const std::vector<MeshTopology>& meshes, Reduction reduction);

}  // namespace qloss
