// autograd.h: grad mode, recording ops on the tape, and the helpers every backward uses.
//
// An op is written as follows, forward and backward together:
//   Tensor relu(const Tensor& x) {
//     Tensor y = empty_like_shape(x.shape());
//     ... forward into y ...
//     record(y, Op::relu, {x}, [x](TensorImpl& y) { ... accumulate into grad_or_null(x) ... });
//     return y;
//   }
// The Op comes from the one list of ops (core/op_list.h); a fused op's closure only calls its
// named *_backward function with the state it saved.
// record() attaches the closure only when grad mode is on and some input requires grad, so no-grad
// work (evaluation, kNN) builds no graph at all. A closure captures its inputs by value (handles)
// and must never capture its output (that would be a reference cycle): the output is passed in.
#pragma once
#include <functional>
#include <vector>

#include "core/tensor.h"

namespace qloss {

bool grad_enabled();

// Grad mode set to `on` within its scope. Grad mode is per thread: a parallel job that records ops
// takes its caller's mode with this.
class GradModeScope {
 public:
  explicit GradModeScope(bool on);
  ~GradModeScope();
  GradModeScope(const GradModeScope&) = delete;
  GradModeScope& operator=(const GradModeScope&) = delete;

 private:
  bool previous_;
};

// Within its scope no op records a graph (like torch.no_grad()).
class NoGradGuard : public GradModeScope {
 public:
  NoGradGuard() : GradModeScope(false) {}
};

// Ops recorded within its scope (on this thread) belong to group `id` >= 0. A group is a promise of
// the code that records it: its nodes share no input that requires grad with another group's
// nodes, and need nothing else that is shared (an MPI sum, say) — like the decoder's patches, each
// with its own parameters and its own copy of the latent. The reverse sweep may then run the
// backward of several groups at once, one thread each (reverse_sweep in autograd.cpp).
class NodeGroup {
 public:
  explicit NodeGroup(int id);
  ~NodeGroup();
  NodeGroup(const NodeGroup&) = delete;
  NodeGroup& operator=(const NodeGroup&) = delete;
 private:
  int previous_;
};

// Attach the backward of op `op` to `out` if grad mode is on and any input requires grad.
void record(Tensor& out, Op op, std::vector<Tensor> inputs,
            std::function<void(TensorImpl& out)> backward);

// The gradient buffer of an input inside a backward closure, or nullptr when that input does not
// require grad (then its gradient is not computed at all).
float* grad_or_null(const Tensor& t);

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

// A new leaf that shares nothing with the graph: same values, no gradient history.
Tensor detach(const Tensor& x);

}  // namespace qloss
