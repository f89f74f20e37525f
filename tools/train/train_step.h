// train_step.h: one training step — forward → loss → backward → update (Adam) — shared by
// `qloss train` and `qloss bench` so that the benchmark times exactly what training runs.
#pragma once
#include <optional>
#include <string>

#include "core/rng.h"
#include "losses/combined.h"
#include "nn/adam.h"
#include "nn/autoencoder.h"
#include "core/batch_comm.h"

namespace qloss {

// The combined loss of one forward pass; throws naming `where` and the term if a value is not finite.
// l1_reduction as combined_loss's.
LossValues checked_loss(const Tensor& Y, const LossTargets& t, const LossWeights& weights, Reduction reduction,
                        const std::string& where, std::optional<Reduction> l1_reduction = std::nullopt);

// Testing only (qloss train --inject-nan WHAT@STEP): plant a NaN in the step's reconstruction
// (so the loss is NaN), in the first parameter's gradient after backward, or in the first
// parameter after Adam's update — to see each check stop training.
enum class InjectNan { None, Loss, Grad, Param };

// Where Adam's update runs. InBackward (the default, what `qloss train` does): from the reverse
// sweep's leaf hook, each parameter updated and its gradient freed as soon as the gradient is
// complete, so the gradients of the whole model never exist together. AfterBackward: the textbook
// order, a plain backward() keeping every gradient, then Adam over every parameter. Bit for bit the
// same parameters, losses and optimiser state (tests/tools/test_train.cpp); InBackward needs less
// memory.
enum class Update { InBackward, AfterBackward };

// One optimisation step on the batch `t` with decoder uv drawn from `uv`. `where` names the step in
// error messages ("epoch 3, batch 7"). Throws, naming the step and the loss term or the tensor, when
// a loss value, a gradient, a parameter or a buffer is not finite (nn/finite.h). Returns the loss
// values of the forward pass.
//
// Data-parallel (shard.global > 0, batch_comm() of R > 1 ranks: tools/mpi/): t is this rank's
// shard of a global batch of shard.global shapes. Every reduction of the losses is core's
// batch_mean over the whole batch, so the loss values are the whole batch's on every rank and each
// rank's gradients its shard's part. The parameters' gradients, once complete, are summed across
// ranks in a fixed order before Adam uses them, so every rank makes the same update: in buckets of
// about 4 MB in the order the backward sweep completes them, each sum started
// (batch_comm().start_sum) as soon as its bucket is full and running while the sweep goes on.
LossValues train_step(AutoEncoder& model, Adam& opt, const LossTargets& t, Rng& uv, const LossWeights& weights,
                      Reduction reduction, const std::string& where, InjectNan inject = InjectNan::None,
                      std::optional<Reduction> l1_reduction = std::nullopt, Update update = Update::InBackward,
                      const BatchShard& shard = {});

}  // namespace qloss
