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

// kBounded (the default) finds each row's k smallest by first bounding the k-th distance from
// block minima (knn.cpp); kOnePass is the plain one-pass insertion over the whole row, its test
// oracle: both give the same indices for the same distances, bit for bit.
enum class KnnSelect { kBounded, kOnePass };

Indices knn(const Tensor& feat, int64_t k, KnnSelect select = KnnSelect::kBounded);

}  // namespace qloss
