// train_step.cpp: the training step — forward, loss, backward, update — as a textbook writes it,
// and the choice of step by tier (the fast tier's is tools/train/overlap.cpp).
#include "tools/train/train_step.h"

#include <cmath>

#include "core/error.h"
#include "core/kernels.h"
#include "core/profile.h"
#include "nn/finite.h"
#include "tools/train/inject_nan.h"
#include "tools/train/overlap.h"

namespace qloss {

LossValues checked_loss(const Tensor& Y, const LossTargets& t, const StepLoss& loss) {
  LossValues v = combined_loss(Y, t, loss.weights, loss.reduction, loss.l1_reduction);
  for (auto& [name, value] : v.terms)
    QLOSS_CHECK(std::isfinite(value), loss.where, ": the ", name, " loss is ", value,
                " — training stopped; the last checkpoint is the last good state");
  return v;
}

LossValues forward_loss(AutoEncoder& model, const LossTargets& batch, Rng& uv, const StepLoss& loss) {
  Tensor Y = model.forward(batch.points, &uv, loss.shard);
  plant_nan(InjectNan::Loss, Y.data());  // testing (inject_nan.h)
  StageTimer timer("loss");  // the stages of `qloss bench` (core/profile.h)
  return checked_loss(Y, batch, loss);
}

void update_slot(AutoEncoder& model, Adam& opt, size_t slot, const std::string& where) {
  StageTimer optimiser("optimiser");
  Adam::Slot& s = opt.slots()[slot];
  if (slot == 0) plant_nan(InjectNan::Grad, s.param.grad_data());
  bool finite = opt.update(slot);  // false: a NaN or Inf in the gradient or the new value
  if (slot == 0 && plant_nan(InjectNan::Param, s.param.data())) finite = false;  // as if Adam made it
  if (!finite) {  // name the tensor and the element, and stop
    check_finite_gradient(s, where);
    check_finite_state(model, where);
  }
  s.param.zero_grad();
}

LossValues textbook_step(AutoEncoder& model, Adam& opt, const LossTargets& batch, Rng& uv, const StepLoss& loss) {
  QLOSS_CHECK(batch_comm().size() == 1, "the textbook step runs in one process");
  const LossValues v = forward_loss(model, batch, uv, loss);  // forward, loss
  {
    StageTimer timer("backward");
    opt.zero_grad();
    Tensor(v.total).backward();  // every gradient, kept
  }
  opt.begin_step();  // update: Adam over every parameter
  for (size_t slot = 0; slot < opt.slots().size(); ++slot) update_slot(model, opt, slot, loss.where);
  StageTimer timer("optimiser");
  check_finite_buffers(model, loss.where);
  return v;
}

LossValues train_step(AutoEncoder& model, Adam& opt, const LossTargets& batch, Rng& uv, const StepLoss& loss) {
  if (plain_kernels()) return textbook_step(model, opt, batch, uv, loss);
  return overlapped_step(model, opt, batch, uv, loss);
}

}  // namespace qloss
