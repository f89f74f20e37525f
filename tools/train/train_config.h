// train_config.h: every setting of a training run (TrainConfig), and its config.json — a run
// folder's config.json holds them all, so `qloss train --resume RUN` needs no flags.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/kernels.h"
#include "geometry/normals.h"
#include "losses/combined.h"
#include "nn/autoencoder.h"
#include "tools/train/inject_nan.h"

namespace qloss {

// --checkpoint-every's default, 10 minutes: the most work a kill -9 or a crash can lose, for one
// checkpoint write per 10 minutes (the paper preset's 0.53 GB: 6 s measured, 1 %; README, "Reliability").
constexpr double kCheckpointEveryDefault = 600.0;

struct TrainConfig {
  std::string data, out;
  std::vector<std::string> more_data;  // further dataset folders: their train / test splits join data's
  std::string calibration;             // how the loss weights were chosen, when not by hand (qloss experiment)
  std::string init_from;               // --init-from: the weights a fresh run starts from (trained_model.h checkpoint_of)
  ModelConfig model;
  LossWeights weights;
  Reduction reduction = Reduction::PaperSum;
  std::optional<Reduction> l1_reduction;            // the L1 term's, when not `reduction` (--l1-reduction)
  NormalWeighting normals = NormalWeighting::Area;  // of the normal loss's vertex normals (--normals)
  std::string init = "paper";  // paper or pytorch (nn/layers.h, InitScheme)
  // ema: BatchNorm's running statistics are PyTorch's moving averages (momentum 0.1). recompute:
  // before each test evaluation and checkpoint, tools/train/update_bn.h recomputes them for the epoch's final
  // weights over up to 64 train shapes (evenly spread over the train split). Training itself uses batch
  // statistics either way, so the weights are the same; only eval-mode outputs differ.
  std::string bn_stats = "ema";
  // The tier that computes the model (core/kernels.h): fast (default) or plain. The two train the
  // same model to rounding, not to the bit, so a run keeps its tier (config.json, "kernels").
  Kernels kernels = Kernels::fast;
  int64_t epochs = 100, batch = 16, lr_step = 100, seed = 1, threads = 1;
  double lr = 1e-3, lr_decay = 0.8, weight_decay = 0.0;
  // --time-budget: while > 0, epochs is only the most there may be; after the first epoch the loop
  // fixes epochs = the count that fits this many seconds on this machine (and lr_step =
  // lr_step_fraction of it when that is > 0), writes them into config.json and sets these to 0, so
  // the run is an ordinary one: the same flags with --epochs and --lr-step give the same bytes.
  double time_budget = 0.0, lr_step_fraction = 0.0;
  // --checkpoint-every: a mid-epoch last.safetensors at most this often, in seconds (0: after every
  // step; negative: off, only at epoch ends and stops). It changes when files are written, never
  // what is trained: a run resumed from any of them is bit-identical.
  double checkpoint_every = kCheckpointEveryDefault;
  bool augment = false;
  int64_t stop_after_steps = 0;  // testing: behave as if Ctrl-C came after this many steps (0: never)
  InjectNan inject_nan = InjectNan::None;  // testing (--inject-nan WHAT@STEP): a NaN planted in ...
  int64_t inject_nan_step = 0;             // ... this step of the run (1 = its first), see inject_nan.h
  // Not saved: called after each finished epoch (1-based), once its files are written, with that
  // epoch's seconds (qloss experiment's progress line; tests/tools/test_soak.cpp measures each epoch).
  std::function<void(int64_t epoch, double seconds)> on_epoch;
};

// --loss "chamfer=1,quadric=0.5" -> weights (terms not named are 0); throws on unknown names or
// bad numbers. format_loss_weights is the inverse, every term named (config.json's "loss").
LossWeights parse_loss_weights(const std::string& spec);
std::string format_loss_weights(const LossWeights& w);

std::string config_to_json(const TrainConfig& c);
// Every setting is checked against the ranges the train flags accept, so a hand-edited or
// corrupt config.json cannot ask for a model or a batch larger than those. `path` names the file
// in errors; load_config reads it (refusing a missing, empty or non-regular file by name).
TrainConfig config_from_json(const std::string& text, const std::string& path);
TrainConfig load_config(const std::string& path);

// --time-budget, after the first epoch this process ran (`epoch`, 1-based): epochs = how many fit
// c.time_budget seconds when loading took `setup_seconds` and an epoch (its test loss and
// checkpoint included) `epoch_seconds` — at least 1, at most c.epochs — and lr_step with it;
// printed, then the budget cleared (see above).
void settle_time_budget(TrainConfig& c, double setup_seconds, int64_t epoch, double epoch_seconds);

}  // namespace qloss
