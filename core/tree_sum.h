// tree_sum.h: the one order in which qloss adds the per-shape partials of a batch.
//
// Every sum over the shapes of a batch (a weight's gradient, a BatchNorm channel's statistics, a
// loss) is formed from one partial per shape, each computed the same way whatever else is in the
// batch, and the B partials are added in a fixed pairwise tree: [0, B) is split into its first
// ⌈B / 2⌉ shapes and the rest, each half summed the same way, and the two halves added. Any node
// of the tree — a run of shapes that the tree splits off — is summed exactly as if it were a batch
// of its own. So the ranks of a data-parallel run (core/batch_comm.h) reach the single process's
// bits at any rank count R and any batch: each rank's shard is one node (tree_shards), each rank
// sums its shard's tree, and the R partials are added in the tree's own order over those nodes
// (tree_sum_shards). (Pairwise adds also round less than a running sum: O(log B), not O(B).)
#pragma once
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace qloss {

// parts[b * stride + i] for b in [0, count) and i < width (stride ≥ width): on return parts[i]
// holds the tree sum over b. A range of columns of a wider array sums alone, with the same bits as
// in the whole (the other rows are overwritten). T is float or double; the adds are in T.
template <class T>
void tree_sum(T* parts, int64_t count, int64_t width, int64_t stride) {
  if (count <= 1) return;
  const int64_t left = (count + 1) / 2;
  tree_sum(parts, left, width, stride);
  T* right = parts + left * stride;
  tree_sum(right, count - left, width, stride);
  for (int64_t i = 0; i < width; ++i) parts[i] += right[i];
}

// The same with the rows packed: parts[b * width + i].
template <class T>
void tree_sum(T* parts, int64_t count, int64_t width) {
  tree_sum(parts, count, width, width);
}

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
