// chamfer.h: the Chamfer distance between point sets, with its nearest-neighbour correspondences.
//
// For X (B, N, 3) (the input) and Y (B, M, 3) (the reconstruction):
//   d_x[i] = min_j |x_i − y_j|²   (nearest output point of each input point: x_to_y[i] = argmin)
//   d_y[j] = min_i |x_i − y_j|²   (nearest input point of each output point: y_to_x[j])
//   PaperSum: loss = mean over b of (Σ_i d_x + Σ_j d_y)   (the paper code, average=False)
//   Mean:     loss = mean(d_x) + mean(d_y)                (AtlasNet)
// Ties go to the lowest index. The search is tiled and never forms the B x N x M matrix (memory
// O(B (N + M))); it computes squared differences, not |x|² + |y|² − 2 x·y (which cancels badly).
// The gradient is exact: that of |x_i − y_{x_to_y[i]}|² (and the other direction) with the argmin
// held fixed, formed from gather, sub, square and sum, whose gradients core/ checks.
#pragma once
#include "core/tensor.h"
#include "losses/targets.h"

namespace qloss {

// For every point of P (B, N, 3), the index of its nearest point in Q (B, M, 3): (B, N). No graph.
Indices nearest_neighbours(const Tensor& P, const Tensor& Q);

// Y (B, M, 3) and indices (B, N) into its points -> (B, N, 3) with row i = Y[b, index[b, i]].
// Differentiable in Y.
Tensor matched_points(const Tensor& Y, const Indices& index);

struct ChamferResult {
  Tensor loss;          // scalar
  Tensor dist_x;        // (B, N) d_x
  Tensor dist_y;        // (B, M) d_y
  Indices x_to_y;       // (B, N)
  Indices y_to_x;       // (B, M)
};

ChamferResult chamfer(const Tensor& X, const Tensor& Y, Reduction reduction);

}  // namespace qloss
