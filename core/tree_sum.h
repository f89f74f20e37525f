// tree_sum.h: the one order in which qloss adds the per-shape partials of a batch.
//
// Every sum over the shapes of a batch (a weight's gradient, a BatchNorm channel's statistics, a
// loss) is formed from one partial per shape, each computed the same way whatever else is in the
// batch, and the B partials are added in a fixed pairwise tree: [0, B) is split into its first
// ⌈B / 2⌉ shapes and the rest, each half summed the same way, and the two halves added. So any
// node of the tree sums exactly as a batch of its own would: the ranks of a data-parallel run
// reach the single process's bits by each summing one node (core/batch_comm.h's tree_shards).
// Pairwise adds also round less than a running sum: O(log B), not O(B).
#pragma once
#include <cstdint>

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

}  // namespace qloss
