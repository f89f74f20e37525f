// train_step.cpp: the training step.
#include "tools/train_step.h"

#include <cmath>

#include "core/error.h"

namespace qloss {

LossValues checked_loss(const Tensor& Y, const LossTargets& t, const LossWeights& weights, Reduction reduction,
                        const std::string& where) {
  LossValues v = combined_loss(Y, t, weights, reduction);
  for (auto& [name, value] : v.terms)
    QLOSS_CHECK(std::isfinite(value), where, ": the ", name, " loss is ", value,
                " — training stopped; the last checkpoint is the last good state");
  return v;
}

LossValues train_step(AutoEncoder& model, Adam& opt, const LossTargets& t, Rng& uv, const LossWeights& weights,
                      Reduction reduction, const std::string& where) {
  LossValues v = checked_loss(model.forward(t.points, &uv), t, weights, reduction, where);
  opt.zero_grad();
  v.total.backward();
  opt.step();
  return v;
}

}  // namespace qloss
