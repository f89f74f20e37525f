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
// epoch, which are not) and last.safetensors, the model after the last finished epoch (or where a
// signal stopped it, or the latest --checkpoint-every checkpoint in the epoch). No "best" epoch is kept: choosing one by the test loss would choose on the
// test set, so every command uses the final model.
//
// Crash safety: every file is written atomically (core/io/atomic_file.h): config.json and a first
// last.safetensors before the first step; at the end of an epoch metrics.csv and timing.csv, then
// last.safetensors; mid-epoch, after a step, last.safetensors when --checkpoint-every's time has
// passed since the last one (rank 0 alone: it changes when files are written, not what is trained). Killed at any moment, a run continues with --resume from its last.safetensors,
// metrics.csv and timing.csv cut back to that checkpoint's epoch, and ends bit-identical to a run
// never interrupted. A NaN or Inf in a loss term, a gradient, a parameter or a buffer stops
// training with an Error naming the step and the term or tensor, before any checkpoint of the
// poisoned model is written.
#pragma once
#include "tools/train/train_config.h"

namespace qloss {

// Preemption: SIGINT (Ctrl-C), SIGTERM (kill, scancel, docker stop) and SIGUSR1 (Slurm's --signal)
// while training runs only set a flag; the step in flight finishes, every rank agrees on the stop
// in that step's any_rank_stops (shard.h), rank 0 saves last.safetensors and prints how to resume.
// A signal during an epoch's test pass stops before the next epoch's first step.
//
// Runs (or continues, when RUN_DIR has a last checkpoint and `resume`) the training. Returns 0 when
// all epochs are done, 128 + the signal when one stopped it (a checkpoint was written first): 130
// Ctrl-C (and --stop-after-steps), 143 SIGTERM, 138 SIGUSR1.
int run_training(const TrainConfig& c, bool resume);

// Whether `code` is run_training's for a stop by a signal (the run can be resumed).
bool stopped_by_signal(int code);

}  // namespace qloss
