// update_bn.h: BatchNorm running statistics recomputed for the current weights.
//
// In training mode BatchNorm normalises with the batch's statistics and keeps running averages
// (momentum 0.1) for eval. Early in training the weights move faster than that average follows,
// and running_var starts at 1 while many channels' variances are orders of magnitude smaller, so
// eval-mode outputs (test losses, checkpoints) lag the trained network by tens of steps: with 4
// steps per epoch the test loss sits far above the train loss for dozens of epochs and then drops.
// update_bn_statistics replaces the running statistics with the plain mean over `batches` forward
// passes of each layer's batch mean and unbiased batch variance, as torch.optim.swa_utils.update_bn
// does (momentum None: the cumulative average, here as momentum 1 / t for the t-th pass; the
// average is that of float updates, so equal to the exact mean up to float rounding). Parameters,
// gradients and num_batches_tracked are left as they were; only running_mean / running_var change.
#pragma once
#include <cstdint>
#include <functional>

#include "nn/module.h"

namespace qloss {

// Calls forward(t) for t = 0 .. batches - 1 with the model in training mode and no autograd tape;
// forward runs the model on batch t (at least 2 shapes: BatchNorm). The model's mode is restored.
void update_bn_statistics(Module& model, int64_t batches, const std::function<void(int64_t)>& forward);

}  // namespace qloss
