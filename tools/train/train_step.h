// train_step.h: one training step — forward → loss → backward → update (Adam) — shared by
// `qloss train` and `qloss bench` so that the benchmark times exactly what training runs.
#pragma once
#include <optional>
#include <string>

#include "core/batch_comm.h"
#include "core/rng.h"
#include "losses/combined.h"
#include "nn/adam.h"
#include "nn/autoencoder.h"

namespace qloss {

// What a step optimises, and how it names itself in errors ("epoch 3, batch 7").
struct StepLoss {
  LossWeights weights;
  Reduction reduction = Reduction::PaperSum;
  std::optional<Reduction> l1_reduction = std::nullopt;  // the L1 term's, when not `reduction` (combined_loss)
  std::string where = "step";
  BatchShard shard = {};  // data-parallel: this rank's part of the batch (tools/train/overlap.h)
};

// The combined loss of one forward pass; throws naming `where` and the term if a value is not finite.
LossValues checked_loss(const Tensor& Y, const LossTargets& t, const StepLoss& loss);

// One optimisation step on `batch`, with the decoder's uv drawn from `uv`; returns the loss values
// of its forward pass. Throws, naming the step and the loss term or the tensor, when a loss value, a
// gradient, a parameter or a buffer is not finite (nn/finite.h): training stops before a fault can
// reach a checkpoint.
//   plain tier (core/kernels.h): textbook_step, below.
//   fast tier: overlapped_step (tools/train/overlap.h) — Adam inside the backward sweep, and with
//   MPI ranks the gradients' sums across ranks overlapping it. The same parameters, bit for bit, as
//   textbook_step in the fast tier (tests/tools/test_train.cpp).
LossValues train_step(AutoEncoder& model, Adam& opt, const LossTargets& batch, Rng& uv, const StepLoss& loss);

// The step as a textbook writes it: forward, loss, backward (Tensor::backward: every gradient
// kept), then Adam over every parameter. One process only.
LossValues textbook_step(AutoEncoder& model, Adam& opt, const LossTargets& batch, Rng& uv, const StepLoss& loss);

// Testing only (qloss train --inject-nan WHAT@STEP): the next step plants a NaN in its
// reconstruction (so the loss is NaN), in the first parameter's gradient after backward, or in
// the first parameter after Adam's update — to see each check stop training. The one hook: set
// before a step, cleared by it.
enum class InjectNan { None, Loss, Grad, Param };
void inject_nan_next_step(InjectNan what);
InjectNan take_injected_nan();  // the planted fault, once (the steps call it)

// The forward pass and its checked loss, shared by both step kinds (timed as the "loss" stage);
// `fault` Loss plants its NaN in the reconstruction first.
LossValues forward_loss(AutoEncoder& model, const LossTargets& batch, Rng& uv, const StepLoss& loss, InjectNan fault);

// Adam's update of one parameter (slot) with its finiteness checks, then its gradient dropped: the
// one update both step kinds run. `fault` is the step's --inject-nan.
void update_slot(AutoEncoder& model, Adam& opt, size_t slot, const std::string& where, InjectNan fault);

}  // namespace qloss
