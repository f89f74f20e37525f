// batch_comm.h: how the processes that share one global batch combine their partial sums —
// data-parallel training (`qloss-mpi train`, tools/mpi/). Each of R ranks runs forward and
// backward on its shard of every global batch; BatchNorm's statistics and backward sums
// (nn/fast/bn_kernels.h), the step's loss values and the parameter gradients (tools/train/) are sums
// over the whole batch, so the ranks add their per-shard partials here.
//
// One process-wide communicator, batch_comm(). By default it is the single-process one: rank 0 of
// 1, and sum() leaves the values as they are, so `qloss` (which has no MPI) runs exactly the code
// it ran before. qloss-mpi installs its MPI communicator with set_batch_comm at start.
//
// sum() is deterministic: values[i] becomes the sum of every rank's values[i] added in one fixed
// order (in the values' own type), the same bits on every rank and in every run — never an
// MPI_SUM, whose order of additions is unspecified. By default that order is core/tree_sum.h's
// pairwise tree over the ranks 0, 1, ..., R − 1. During a training step (ShardedSums below) the
// ranks' values are partial sums over their shards of the global batch, each shard a node of the
// batch's tree (tree_shards, below), and they are added in that tree's order
// (tree_sum_shards), a rank without shapes left out: the single process's bits at any R and any
// batch. It is collective: every rank calls it at the same point of the same computation with the
// same n, which holds because every rank runs the same model on shards of the same batch.
#pragma once
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/tree_sum.h"

namespace qloss {

// What a communicator has done so far (qloss-mpi bench): sum() calls, values summed, bytes this
// rank sent, seconds spent inside sum().
struct BatchTraffic {
  int64_t calls = 0, values = 0, bytes_sent = 0;
  double seconds = 0.0;
};

class BatchComm {
 public:
  virtual ~BatchComm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // values[0, n) <- Σ over ranks in the tree (see above). Collective.
  virtual void sum(double* values, int64_t n) = 0;
  virtual void sum(float* values, int64_t n) = 0;
  virtual BatchTraffic traffic() const { return {}; }

  // The same sums, overlapped with computation (the gradients, during the backward sweep):
  // start_sum hands values[0, n) over — it must stay alive and untouched until the sum is done —
  // and returns at once; sums_done() lets the started sums advance and returns how many have been
  // done since the start, in the order started; wait_sums() finishes all. They use a channel of
  // their own, so sum() may be called between them; every rank starts them in the same order.
  // By default (one process; or a communicator without them) start_sum sums at once.
  virtual void start_sum(float* values, int64_t n) {
    sum(values, n);
    ++sums_done_;
  }
  virtual int64_t sums_done() { return sums_done_; }
  virtual void wait_sums() {}

  // The order of the sums (see above): 0, the tree over the ranks; else the shards of a global
  // batch of this many shapes. sum_bounds(): the shards whose partials the ranks hold, as
  // tree_shards(shapes, R), or 0, 1, ..., R.
  int64_t batch_shapes() const { return batch_shapes_; }
  void set_batch_shapes(int64_t shapes);
  const std::vector<int64_t>& sum_bounds();

 private:
  int64_t sums_done_ = 0, batch_shapes_ = 0;
  std::vector<int64_t> bounds_;  // sum_bounds(), once computed
};

// The installed communicator, or the single-process one.
BatchComm& batch_comm();
// Installs `comm` (not owned; it must outlive its use), or with nullptr the single-process one.
void set_batch_comm(BatchComm* comm);

// While alive, batch_comm() is the single-process one: for a pass that one rank runs alone on a
// whole batch (rank 0's test evaluation and BatchNorm recompute: tools/train/trainer.cpp).
class LocalPass {
 public:
  LocalPass();
  ~LocalPass();
  LocalPass(const LocalPass&) = delete;
  LocalPass& operator=(const LocalPass&) = delete;

 private:
  BatchComm* saved_;
};

// While alive, batch_comm()'s sums are of the ranks' shard partials of a global batch of `shapes`
// shapes (see above; rank r's shard is node r of tree_shards(shapes, R): tools/train/shard.h).
class ShardedSums {
 public:
  explicit ShardedSums(int64_t shapes);
  ~ShardedSums();
  ShardedSums(const ShardedSums&) = delete;
  ShardedSums& operator=(const ShardedSums&) = delete;

 private:
  int64_t saved_;
};

// Which part of a global batch a forward pass sees: its B shapes are shapes [first, first + B) of
// a global batch of `global` shapes (0: the batch is whole). The model's per-shape random draws
// (the encoder's point subsets, the decoder's uv: nn/autoencoder.h, nn/atlasnet.h) follow the
// global index, so a shard draws for each of its shapes what a single process draws for it.
struct BatchShard {
  int64_t first = 0, global = 0;
};

// ---- the shards: core/tree_sum.h's tree cut into nodes, one per rank.

// The shards of a batch of `count` shapes over `parts` ranks (parts ≥ 1): nodes of the tree, in
// order, covering [0, count). From the root, the largest node (the leftmost of equal ones) is
// split in two until there are `parts` nodes or all hold one shape: the most even split into
// nodes. Part r's shapes are [bounds[r], bounds[r + 1]); parts past `count` shapes get the empty
// [count, count). E.g. 16 shapes over 4: 4, 4, 4, 4; 15 over 2: 8, 7; 16 over 3: 4, 4, 8; 3 over
// 4: 1, 1, 1, 0.
inline std::vector<int64_t> tree_shards(int64_t count, int parts) {
  std::vector<int64_t> bounds = {0, count};  // the nodes [bounds[k], bounds[k + 1])
  while (int64_t(bounds.size()) - 1 < parts) {
    size_t widest = 0;
    for (size_t k = 1; k + 1 < bounds.size(); ++k)
      if (bounds[k + 1] - bounds[k] > bounds[widest + 1] - bounds[widest]) widest = k;
    const int64_t lo = bounds[widest], hi = bounds[widest + 1];
    if (hi - lo <= 1) break;
    bounds.insert(bounds.begin() + int64_t(widest) + 1, lo + (hi - lo + 1) / 2);
  }
  bounds.resize(size_t(parts) + 1, count);
  return bounds;
}

namespace detail {
// The sum over the tree's node [lo, hi), from the parts' rows: the row it is left in.
template <class T>
int64_t sum_nodes(T* parts, const std::vector<int64_t>& bounds, int64_t lo, int64_t hi, int64_t width,
                  int64_t stride) {
  const size_t r = size_t(std::lower_bound(bounds.begin(), bounds.end(), lo) - bounds.begin());  // the shard from lo
  if (r + 1 < bounds.size() && bounds[r] == lo && bounds[r + 1] == hi) return int64_t(r);
  if (hi - lo <= 1) throw std::logic_error("tree_sum_shards: a shard is not a node of the tree");
  const int64_t mid = lo + (hi - lo + 1) / 2;
  const int64_t left = sum_nodes(parts, bounds, lo, mid, width, stride);
  const T* right = parts + sum_nodes(parts, bounds, mid, hi, width, stride) * stride;
  T* into = parts + left * stride;
  for (int64_t i = 0; i < width; ++i) into[i] += right[i];
  return left;
}
}  // namespace detail

// parts[r * stride + i] for i < width: part r's tree sum over its shard [bounds[r], bounds[r + 1])
// of tree_shards(count, R). On return parts[i] holds the tree sum over [0, count) — tree_sum's
// bits over the shapes' partials — the R partials added in the tree's order; empty shards' rows
// are not read. With bounds 0, 1, ..., R (count = R), tree_sum over the R rows.
template <class T>
void tree_sum_shards(T* parts, const std::vector<int64_t>& bounds, int64_t width, int64_t stride) {
  if (bounds.back() > 0) detail::sum_nodes(parts, bounds, 0, bounds.back(), width, stride);
}

}  // namespace qloss
