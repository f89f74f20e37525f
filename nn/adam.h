// adam.h: the Adam optimiser (Kingma & Ba 2015) exactly as torch.optim.Adam (PyTorch 1.13,
// amsgrad off), and the StepLR schedule.
//
// Per parameter p with gradient g, at step t = 1, 2, ...:
//   g ← g + weight_decay · p                     (L2 penalty, when weight_decay > 0)
//   m ← β1 m + (1 − β1) g,   v ← β2 v + (1 − β2) g²
//   p ← p − (lr / (1 − β1^t)) · m / (sqrt(v) / sqrt(1 − β2^t) + eps)
// The bias corrections are computed in double and applied in float32, as PyTorch does.
#pragma once
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/tensor.h"

namespace qloss {

struct AdamOptions {
  double lr = 1e-3, beta1 = 0.9, beta2 = 0.999, eps = 1e-8, weight_decay = 0.0;
};

class Adam {
 public:
  // params: named parameters (the names key the optimiser state in checkpoints).
  Adam(std::vector<std::pair<std::string, Tensor>> params, AdamOptions options = {});
  void step();       // parameters without a gradient are skipped, as in PyTorch
  void zero_grad();  // drops every parameter's gradient

  // step() in pieces, bit for bit the same: begin_step() once (t ← t + 1), then update(i) for
  // each slot — e.g. from backward(root, hook) as each gradient completes (tools/train/train_step.cpp).
  void begin_step();
  // Returns false when a gradient element or an updated parameter is NaN or ±Inf (checked in the
  // same pass); skipped (true) when the parameter has no gradient.
  bool update(size_t slot);
  int64_t slot_of(const TensorImpl* param) const;  // −1 when not one of this optimiser's

  struct Slot {
    std::string name;
    Tensor param;
    std::vector<float> exp_avg, exp_avg_sq;  // m and v
  };
  std::vector<Slot>& slots() { return slots_; }
  const std::vector<Slot>& slots() const { return slots_; }

  AdamOptions options;
  int64_t steps = 0;  // t, shared by all parameters (they all step together here)

 private:
  std::vector<Slot> slots_;
  std::unordered_map<const TensorImpl*, int64_t> index_;
};

// lr(epoch) = base_lr · gamma^floor(epoch / step_size), as torch.optim.lr_scheduler.StepLR with
// scheduler.step() called once per epoch (closed form, so resuming at any epoch gives the same lr).
double step_lr(double base_lr, int64_t epoch, int64_t step_size, double gamma);

}  // namespace qloss
