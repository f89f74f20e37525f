// train_step.h: one training step — forward, losses, backward, Adam — shared by `qloss train` and
// `qloss bench` so that the benchmark times exactly what training runs.
#pragma once
#include <string>

#include "core/rng.h"
#include "losses/combined.h"
#include "nn/adam.h"
#include "nn/autoencoder.h"

namespace qloss {

// The combined loss of one forward pass; throws naming `where` and the term if a value is not finite.
LossValues checked_loss(const Tensor& Y, const LossTargets& t, const LossWeights& weights, Reduction reduction,
                        const std::string& where);

// One optimisation step on the batch `t` with decoder uv drawn from `uv`. `where` names the step in
// error messages ("epoch 3, batch 7"). Returns the loss values of the forward pass.
LossValues train_step(AutoEncoder& model, Adam& opt, const LossTargets& t, Rng& uv, const LossWeights& weights,
                      Reduction reduction, const std::string& where);

}  // namespace qloss
