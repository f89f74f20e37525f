// train_step.cpp: the training step — forward, loss, backward, update — and its two update forms.
#include "tools/train/train_step.h"

#include <cmath>

#include "core/autograd.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/profile.h"
#include "nn/finite.h"

namespace qloss {
namespace {

// Adam's update of one slot, its finiteness checks and the --inject-nan faults; then the slot's
// gradient is dropped. Shared by both update forms, so they run the same arithmetic. Sharded, the
// slot's gradient is first summed across the ranks (the "communication" stage).
void update_slot(AutoEncoder& model, Adam& opt, size_t slot, const std::string& where, InjectNan inject,
                 bool sharded) {
  Adam::Slot& s = opt.slots()[slot];
  if (sharded) {
    StageTimer communication("communication");
    batch_comm().sum(s.param.grad_data(), s.param.numel());
  }
  StageTimer optimiser("optimiser");
  if (inject == InjectNan::Grad && slot == 0) s.param.grad_data()[0] = NAN;
  bool finite = opt.update(slot);  // false: a NaN or Inf in the gradient or the new value
  if (inject == InjectNan::Param && slot == 0) s.param.data()[0] = NAN, finite = false;  // as if Adam made it
  if (!finite) {  // name the tensor and the element, and stop
    check_finite_gradient(s, where);
    check_finite_state(model, where);
  }
  s.param.zero_grad();
}

// checked_loss, timed as the step's "loss" stage; --inject-nan loss plants its NaN in Y first.
LossValues loss_step(Tensor Y, const LossTargets& t, const LossWeights& weights, Reduction reduction,
                     const std::string& where, std::optional<Reduction> l1_reduction, InjectNan inject) {
  if (inject == InjectNan::Loss) Y.data()[0] = NAN;
  StageTimer timer("loss");
  return checked_loss(Y, t, weights, reduction, where, l1_reduction);
}

// Backward of the loss. With Update::InBackward, Adam runs from the reverse sweep's leaf hook
// (backward(root, hook), core/autograd.h): each parameter's gradient is checked, used and freed as
// soon as it is complete, so the gradients of the whole model never exist at once. With
// Update::AfterBackward it is a plain backward(), every gradient kept for update().
void backward_step(AutoEncoder& model, Adam& opt, Tensor loss, Update update, const std::string& where,
                   InjectNan inject, bool sharded) {
  StageTimer timer("backward");
  opt.zero_grad();
  opt.begin_step();
  if (update == Update::AfterBackward) return loss.backward();
  backward(loss, [&](TensorImpl& leaf) {
    const int64_t slot = opt.slot_of(&leaf);
    if (slot >= 0) update_slot(model, opt, size_t(slot), where, inject, sharded);
  });
}

// The update: Adam over every slot in order (Update::AfterBackward; with InBackward it already
// ran), then the BatchNorm buffers' finiteness.
void update_step(AutoEncoder& model, Adam& opt, Update update, const std::string& where, InjectNan inject,
                 bool sharded) {
  if (update == Update::AfterBackward)
    for (size_t slot = 0; slot < opt.slots().size(); ++slot) update_slot(model, opt, slot, where, inject, sharded);
  StageTimer timer("optimiser");
  check_finite_buffers(model, where);
}

}  // namespace

LossValues checked_loss(const Tensor& Y, const LossTargets& t, const LossWeights& weights, Reduction reduction,
                        const std::string& where, std::optional<Reduction> l1_reduction) {
  LossValues v = combined_loss(Y, t, weights, reduction, l1_reduction);
  for (auto& [name, value] : v.terms)
    QLOSS_CHECK(std::isfinite(value), where, ": the ", name, " loss is ", value,
                " — training stopped; the last checkpoint is the last good state");
  return v;
}

LossValues train_step(AutoEncoder& model, Adam& opt, const LossTargets& t, Rng& uv, const LossWeights& weights,
                      Reduction reduction, const std::string& where, InjectNan inject,
                      std::optional<Reduction> l1_reduction, Update update, const BatchShard& shard) {
  const bool sharded = shard.global > 0 && batch_comm().size() > 1;
  Tensor Y = model.forward(t.points, &uv, shard);                                  // forward
  LossValues v = loss_step(Y, t, weights, reduction, where, l1_reduction, inject);  // loss
  if (sharded) {  // this shard's part of the whole batch's mean
    const float part = float(double(t.points.size(0)) / double(shard.global));
    v.total = mul_scalar(v.total, part);
    for (auto& term : v.terms) term.second *= part;
  }
  backward_step(model, opt, v.total, update, where, inject, sharded);  // backward
  update_step(model, opt, update, where, inject, sharded);             // update
  return v;
}

}  // namespace qloss
