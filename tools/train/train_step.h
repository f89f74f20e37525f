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

// One optimisation step on `batch`, with the decoder's uv drawn from `uv`; returns the loss values
// of its forward pass. A value that is not finite throws, naming the step and the term or tensor
// (nn/finite.h), before it can reach a checkpoint. The plain tier runs textbook_step; the fast tier
// overlapped_step (tools/train/overlap.h): Adam inside the backward sweep — the same parameters,
// bit for bit, as textbook_step in the fast tier (tests/tools/test_train.cpp).
LossValues train_step(AutoEncoder& model, Adam& opt, const LossTargets& batch, Rng& uv, const StepLoss& loss);

// The step as a textbook writes it: forward, loss, backward (Tensor::backward: every gradient
// kept), then Adam over every parameter. One process only.
LossValues textbook_step(AutoEncoder& model, Adam& opt, const LossTargets& batch, Rng& uv, const StepLoss& loss);

// The combined loss of one forward pass; throws naming `where` and the term if a value is not finite.
LossValues checked_loss(const Tensor& Y, const LossTargets& t, const StepLoss& loss);

// The pieces both steps share: the forward pass and its checked loss (timed as `qloss bench`'s
// "loss" stage); Adam's update of one parameter (slot) with its checks, then its gradient dropped.
LossValues forward_loss(AutoEncoder& model, const LossTargets& batch, Rng& uv, const StepLoss& loss);
void update_slot(AutoEncoder& model, Adam& opt, size_t slot, const std::string& where);

}  // namespace qloss
