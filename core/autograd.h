// autograd.h: grad mode, recording ops on the tape, and the helpers every backward uses.
//
// An op is written as follows, forward and backward together:
//   Tensor relu(const Tensor& x) {
//     Tensor y = empty_like_shape(x.shape());
//     ... forward into y ...
//     record(y, Op::relu, {x}, [x](TensorImpl& y) { ... accumulate into grad_or_null(x) ... });
//     return y;
//   }
// The Op comes from the one list of ops (core/op_list.h). record() attaches the closure only when
// grad mode is on and some input requires grad, so no-grad work (evaluation, kNN) builds no graph.
// A closure captures its inputs by value (handles) and must never capture its output (that would
// be a reference cycle): the output is passed in.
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

// The group tag given to the ops recorded on this thread (-1: none). Only the fast tier tags
// nodes (core/fast/wave_sweep.h, NodeGroup); the plain sweep ignores the tag.
int& recording_group();

// Attach the backward of op `op` to `out` if grad mode is on and any input requires grad.
void record(Tensor& out, Op op, std::vector<Tensor> inputs,
            std::function<void(TensorImpl& out)> backward);

// The gradient buffer of an input inside a backward closure, or nullptr when that input does not
// require grad (then its gradient is not computed at all).
float* grad_or_null(const Tensor& t);

// The nodes reachable from root (through inputs that require grad) in post-order: every node
// after its inputs. The reverse sweep (Tensor::backward) runs them in the reverse order.
std::vector<std::shared_ptr<TensorImpl>> topological_order(const std::shared_ptr<TensorImpl>& root);

// A new leaf that shares nothing with the graph: same values, no gradient history.
Tensor detach(const Tensor& x);

}  // namespace qloss
