// knn.h: k nearest neighbours in feature space, the graph of each EdgeConv layer (DGCNN).
//
// For feat (B, N, D): idx (B, N, k), for each point the k points with the smallest squared
// distance |f_i − f_j|² = |f_i|² − 2 f_i·f_j + |f_j|² (the point itself included, as in DGCNN and
// tools/scripts/baseline/dg_atlasnet.py, which computes the same expanded form with one GEMM).
// Neighbours are listed by increasing distance; ties go to the lowest index. No gradient flows
// through the selection.
#pragma once
#include "core/tensor.h"

namespace qloss {

// The graph in the tier's way (core/kernels.h): knn_plain, or knn_fast (nn/fast/knn_fast.h).
Indices knn(const Tensor& feat, int64_t k);

// Every distance of a row, then the k smallest by (distance, index).
Indices knn_plain(const Tensor& feat, int64_t k);

// Shape checks shared by both: feat (B, N, D), 1 <= k <= N.
void check_knn_shape(const Tensor& feat, int64_t k);

}  // namespace qloss
