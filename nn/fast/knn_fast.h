// fast/knn_fast.h: the fast tier's k-NN graph (nn/fast/knn_fast.cpp). Plain counterpart:
// knn_plain (nn/knn.h); the same indices, bit for bit.
#pragma once
#include "core/tensor.h"

namespace qloss {

// kBounded (the default) finds each row's k smallest by first bounding the k-th distance from
// block minima; kOnePass is the one-pass insertion over the whole row: both give the same indices.
enum class KnnSelect { kBounded, kOnePass };

Indices knn_fast(const Tensor& feat, int64_t k, KnnSelect select = KnnSelect::kBounded);

}  // namespace qloss
