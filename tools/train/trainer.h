// trainer.h: the training loop of `qloss train` — the paper's (Adam, StepLR, augmentation, a test
// evaluation every epoch), deterministic and resumable bit for bit.
//
// Every random draw is a function of (seed, what, epoch, position): model init Rng(seed, 1),
// epoch order Rng(seed, 2).split(epoch), augmentation Rng(seed, 3).split(epoch << 32 | position),
// decoder uv Rng(seed, 4).split(global step). A checkpoint therefore needs no RNG state: the
// model, Adam's moments and step count, and where in the epoch it stopped.
//
// RUN_DIR holds config.json (every setting, train_config.h), metrics.csv (one row per epoch: lr and
// the mean train and test loss per term — identical for identical runs), timing.csv (seconds per
// epoch, which are not) and last.safetensors: the model after the last finished epoch, or where a
// signal stopped it, or the latest --checkpoint-every checkpoint. No "best" epoch is kept: choosing
// one by the test loss would choose on the test set, so every command uses the final model.
//
// Crash safety: every file is written atomically (core/io/atomic_file.h), a first last.safetensors
// before the first step, and at an epoch's end metrics.csv and timing.csv before last.safetensors,
// so the CSVs never hold fewer epochs than the checkpoint. Killed at any moment, a run continues with --resume from its
// last.safetensors, metrics.csv and timing.csv cut back to that checkpoint's epoch, and ends
// bit-identical to a run never interrupted. A NaN or Inf in a loss term, a gradient, a parameter or
// a buffer stops training with an Error naming the step and the tensor, before any checkpoint of
// the poisoned model is written.
#pragma once
#include "tools/train/train_config.h"

namespace qloss {

// Runs (or continues, when `resume`) the training. Returns 0 when all epochs are done, 128 + the
// signal when one stopped it (stop_signals.h): the step in flight finishes, every rank agrees on
// the stop (shard.h, any_rank_stops), rank 0 saves last.safetensors and prints how to go on.
int run_training(const TrainConfig& c, bool resume);

}  // namespace qloss
