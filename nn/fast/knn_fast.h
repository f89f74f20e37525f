// fast/knn_fast.h: the fast tier's k-NN graph (nn/fast/knn_fast.cpp). Plain counterpart:
// knn_plain (nn/knn.h); the same indices, bit for bit.
#pragma once
#include <functional>
#include <vector>

#include "core/tensor.h"

namespace qloss {

// kBounded (the default) finds each row's k smallest by first bounding the k-th distance from
// block minima; kOnePass is the one-pass insertion over the whole row: both give the same indices.
enum class KnnSelect { kBounded, kOnePass };

Indices knn_fast(const Tensor& feat, int64_t k, KnnSelect select = KnnSelect::kBounded);

// Testing the two tiers against each other (tests/tools/test_tiers.cpp): within a KnnTape's scope
// knn() (nn/knn.h) records each graph it makes, or, once rewound after recording, returns the
// recorded graphs in order instead: two tiers, whose features differ by rounding, then see the same
// graphs (no near-tie can go either way).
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

  static KnnTape* active();  // the innermost live tape, or null
  // The next recorded graph when replaying; else make(), recorded.
  Indices replay_or_record(const std::function<Indices()>& make);

  std::vector<Indices> graphs;

 private:
  size_t next_ = 0;
  bool replay_ = false;
  KnnTape* previous_;
};

}  // namespace qloss
