// knn.h: k nearest neighbours in feature space, the graph of each EdgeConv layer (DGCNN).
//
// For feat (B, N, D): idx (B, N, k), for each point the k points with the smallest squared
// distance |f_i − f_j|² = |f_i|² − 2 f_i·f_j + |f_j|² (the point itself included, as in DGCNN and
// tools/scripts/baseline/dg_atlasnet.py, which computes the same expanded form with one GEMM).
// Neighbours are listed by increasing distance; ties go to the lowest index. No gradient flows
// through the selection.
#pragma once
#include <vector>

#include "core/tensor.h"

namespace qloss {

// The graph in the tier's way (core/kernels.h): knn_plain, or knn_fast (nn/fast/knn_fast.h).
Indices knn(const Tensor& feat, int64_t k);

// Every distance of a row, then the k smallest by (distance, index).
Indices knn_plain(const Tensor& feat, int64_t k);

// Shape checks shared by both: feat (B, N, D), 1 <= k <= N.
void check_knn_shape(const Tensor& feat, int64_t k);

// Testing (tests/nn/test_tiers.cpp): within a KnnTape scope knn() records each graph it makes,
// or, when the tape already holds graphs, returns them in order instead: two tiers, whose
// features differ by rounding, then see the same graphs (no near-tie can go either way).
class KnnTape {
 public:
  KnnTape();
  ~KnnTape();
  KnnTape(const KnnTape&) = delete;
  KnnTape& operator=(const KnnTape&) = delete;
  // From now on, replay what was recorded (when anything was): the second run of a pair.
  void rewind_if_recorded() {
    next_ = 0;
    replay_ = replay_ || !graphs.empty();
  }

  std::vector<Indices> graphs;

 private:
  friend Indices knn(const Tensor& feat, int64_t k);
  size_t next_ = 0;
  bool replay_ = false;
  KnnTape* previous_;
};

}  // namespace qloss
