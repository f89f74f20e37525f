// trainer.h: the training loop of `qloss train` — the paper's (Adam, StepLR, augmentation, a test
// evaluation every epoch), deterministic and resumable bit for bit.
//
// Every random draw is a function of (seed, what, epoch, position): model init Rng(seed, 1),
// epoch order Rng(seed, 2).split(epoch), augmentation Rng(seed, 3).split(epoch << 32 | position),
// decoder uv Rng(seed, 4).split(global step). A checkpoint therefore needs no RNG state: the
// model, Adam's moments and step count, and where in the epoch it stopped.
//
// RUN_DIR holds config.json (every setting), metrics.csv (one row per epoch: lr and the mean train
// and test loss per term — identical for identical runs), timing.csv (seconds per epoch, which
// are not), last.safetensors and best.safetensors (lowest test loss; train loss without a test set).
//
// Crash safety: every file is written atomically (core/io/atomic_file.h): config.json and a first
// last.safetensors before the first step; at the end of an epoch metrics.csv and timing.csv, then
// best.safetensors, then last.safetensors. Killed at any moment, a run continues with --resume from
// its last.safetensors, metrics.csv and timing.csv cut back to that checkpoint's epoch, and ends
// bit-identical to a run never interrupted. A NaN or Inf in a loss term, a gradient, a parameter or
// a buffer stops training with an Error naming the step and the term or tensor, before any
// checkpoint of the poisoned model is written.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "geometry/normals.h"
#include "core/kernels.h"
#include "losses/combined.h"
#include "nn/autoencoder.h"
#include "tools/train/train_step.h"

namespace qloss {

struct TrainConfig {
  std::string data, out;
  std::vector<std::string> more_data;  // further dataset folders: their train / test splits join data's
  std::string calibration;             // how the loss weights were chosen, when not by hand (qloss experiment)
  ModelConfig model;
  LossWeights weights;
  Reduction reduction = Reduction::PaperSum;
  std::optional<Reduction> l1_reduction;            // the L1 term's, when not `reduction` (--l1-reduction)
  NormalWeighting normals = NormalWeighting::Area;  // of the normal loss's vertex normals (--normals)
  std::string init = "paper";  // paper | pytorch (nn/init.h)
  // ema: BatchNorm's running statistics are PyTorch's moving averages (momentum 0.1). recompute:
  // before each test evaluation and checkpoint, nn/update_bn.h recomputes them for the epoch's final
  // weights over up to 64 train shapes (evenly spread over the train split). Training itself uses batch
  // statistics either way, so the weights are the same; only eval-mode outputs differ.
  std::string bn_stats = "ema";
  // The tier that computes the model (core/kernels.h): fast (default) or plain. The two train the
  // same model to rounding, not to the bit, so a run keeps its tier (config.json, "kernels").
  Kernels kernels = Kernels::fast;
  int64_t epochs = 100, batch = 16, lr_step = 100, seed = 1, threads = 1;
  double lr = 1e-3, lr_decay = 0.8, weight_decay = 0.0;
  bool augment = false;
  int64_t stop_after_steps = 0;  // testing: behave as if Ctrl-C came after this many steps (0: never)
  InjectNan inject_nan = InjectNan::None;  // testing (--inject-nan WHAT@STEP): a NaN planted in ...
  int64_t inject_nan_step = 0;             // ... this step of the run (1 = its first), see train_step.h
  // Not saved: called after each finished epoch (1-based), once its files are written, with that
  // epoch's seconds (qloss experiment's progress line; tests/tools/test_soak.cpp measures each epoch).
  std::function<void(int64_t epoch, double seconds)> on_epoch;
};

// The dataset folders of a run: data, then more_data.
std::vector<std::string> data_folders(const TrainConfig& c);

// Runs (or continues, when RUN_DIR has a last checkpoint and `resume`) the training. Returns 0 when
// all epochs are done, 130 when interrupted (a checkpoint was written first).
int run_training(const TrainConfig& c, bool resume);

// The mean of each loss term over the train split with the model as initialised (seed, init scheme),
// before any update: batches in epoch 1's order, no augmentation, BatchNorm in training mode (batch
// statistics), no gradients. Every term of c.weights with a non-zero weight, in LossValues order,
// as (name, mean). Used to weight a two-term loss so both terms start equal (qloss experiment).
std::vector<std::pair<std::string, double>> initial_loss_terms(const TrainConfig& c);

std::string config_to_json(const TrainConfig& c);
// Every setting is checked against the ranges the train flags accept, so a hand-edited or
// corrupt config.json cannot ask for a model or a batch larger than those. `path` names the file
// in errors; load_config reads it (refusing a missing, empty or non-regular file by name).
TrainConfig config_from_json(const std::string& text, const std::string& path);
TrainConfig load_config(const std::string& path);

}  // namespace qloss
