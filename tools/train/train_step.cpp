// train_step.cpp: the training step.
#include "tools/train/train_step.h"

#include <cmath>

#include "core/autograd.h"
#include "core/error.h"
#include "core/profile.h"
#include "nn/finite.h"

namespace qloss {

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
                      std::optional<Reduction> l1_reduction) {
  Tensor Y = model.forward(t.points, &uv);
  if (inject == InjectNan::Loss) Y.data()[0] = NAN;
  LossValues v;
  {
    StageTimer timer("loss");
    v = checked_loss(Y, t, weights, reduction, where, l1_reduction);
  }
  // Backward and Adam in one sweep: each parameter's gradient is checked, used and freed as soon as
  // it is complete (backward(root, hook), core/autograd.h), so the gradients of the whole model
  // never exist at once. Bit for bit the same as backward() then opt.step() (tests/nn/test_layers).
  {
    StageTimer timer("backward");
    opt.zero_grad();
    opt.begin_step();
    backward(v.total, [&](TensorImpl& leaf) {
      const int64_t slot = opt.slot_of(&leaf);
      if (slot < 0) return;
      StageTimer optimiser("optimiser");
      Adam::Slot& s = opt.slots()[size_t(slot)];
      if (inject == InjectNan::Grad && slot == 0) s.param.grad_data()[0] = NAN;
      bool finite = opt.update(size_t(slot));  // false: a NaN or Inf in the gradient or the new value
      if (inject == InjectNan::Param && slot == 0) s.param.data()[0] = NAN, finite = false;  // as if Adam made it
      if (!finite) {  // name the tensor and the element, and stop
        check_finite_gradient(s, where);
        check_finite_state(model, where);
      }
      s.param.zero_grad();
    });
  }
  StageTimer timer("optimiser");
  check_finite_buffers(model, where);
  return v;
}

}  // namespace qloss
