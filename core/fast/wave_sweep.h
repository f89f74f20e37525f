// fast/wave_sweep.h: the fast tier's reverse sweep (core/fast/wave_sweep.cpp). Its plain
// counterpart is Tensor::backward() (core/autograd.cpp): the same rules in the same order.
#pragma once
#include <functional>
#include <vector>

#include "core/autograd.h"

namespace qloss {

// Ops recorded within its scope (on this thread) belong to group `id` >= 0. A group is a promise of
// the code that records it: its nodes share no input that requires grad with another group's
// nodes, and need nothing else that is shared (an MPI sum, say) — like the decoder's patches, each
// with its own parameters and its own copy of the latent. The reverse sweep may then run the
// backward of several groups at once, one thread each.
class NodeGroup {
 public:
  explicit NodeGroup(int id);
  ~NodeGroup();
  NodeGroup(const NodeGroup&) = delete;
  NodeGroup& operator=(const NodeGroup&) = delete;

 private:
  int previous_;
};

// The reverse sweep from a one-element `root` (seed 1, like root.backward()) that hands each leaf
// requiring grad to `on_leaf` as soon as its gradient is complete — every node using it has run —
// rather than at the end: an optimiser can update that parameter and free its gradient at once, so
// the gradients of the whole model never exist together (PyTorch's post-accumulate-grad hooks).
// A leaf that received no gradient is still handed over (its grad is empty).
using LeafHook = std::function<void(TensorImpl& leaf)>;
void backward(const Tensor& root, const LeafHook& on_leaf);

// The groups the reverse sweep from `root` would run at once with `threads` threads, wave by wave
// (a wave's group ids in the sweep's order); nothing runs. For tests and for reading a graph.
std::vector<std::vector<int>> backward_waves(const Tensor& root, int threads);

}  // namespace qloss
