// train.cpp: `qloss train` — parse the flags into a TrainConfig and run the trainer.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "core/error.h"
#include "core/io/folder_lock.h"
#include "core/parallel.h"
#include "core/batch_comm.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/train/sample.h"
#include "tools/train/trained_model.h"
#include "tools/train/trainer.h"

namespace qloss {

namespace fs = std::filesystem;

// A duration flag (--time-budget, --checkpoint-every): "90s", "6m", "1h30m", "2h" or plain seconds
// ("400"), at least `least` seconds; 0 for "" (not given).
static double duration_flag(const std::string& text, const std::string& flag, double least) {
  if (text.empty()) return 0.0;
  const std::string bad = flag + " must be like 90s, 6m or 1h30m, got '" + text + "'";
  double seconds = 0.0;
  size_t at = 0;
  while (at < text.size()) {
    size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(text.substr(at), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || value < 0) throw UsageError(bad);
    at += used;
    const char unit = at < text.size() ? text[at] : 's';
    if (unit != 'h' && unit != 'm' && unit != 's') throw UsageError(bad);
    seconds += value * (unit == 'h' ? 3600.0 : unit == 'm' ? 60.0 : 1.0);
    if (at < text.size()) ++at;
  }
  if (!(seconds >= least && seconds <= 1e9))
    throw UsageError(flag + " must be between " + (least > 0 ? "1s" : "0") + " and 1e9 s, got '" + text + "'");
  return seconds;
}

// --checkpoint-every off|DURATION (0: after every step); the default for "" (not given).
static double checkpoint_every_flag(const std::string& text) {
  if (text.empty()) return kCheckpointEveryDefault;
  if (text == "off") return -1.0;
  return duration_flag(text, "--checkpoint-every", 0.0);
}

static const char* kTrainUsage =
    "usage: qloss train --data DIR[,DIR...] [--preset lite|paper] [--loss chamfer=1,quadric=1,...] [--epochs E] [--batch B]\n"
    "                   [--time-budget T] [--lr LR] [--lr-step S|P%] [--lr-decay G] [--augment] [--seed S] [--threads T]\n"
    "                   [--kernels plain|fast] [--init-from DIR] [--checkpoint-every T|off] [--out RUN_DIR]\n"
    "       qloss train --resume RUN_DIR [--epochs E] [--threads T] [--checkpoint-every T|off]";

static const char* kTrainHelp =
    "Train the DG-AtlasNet auto-encoder on a prepared dataset (qloss prep).\n\n%s\n\n"
    "  --data DIR[,DIR...] dataset folder(s): samples/, train.txt, test.txt; several folders train on\n"
    "                      their train splits together and test on their test splits together\n"
    "  --preset P          paper (the paper's model, 44.3 M parameters) or lite (0.79 M, minutes on a\n"
    "                      laptop); default lite\n"
    "  --loss SPEC         weights of the terms chamfer, quadric, surface, normal, l1 (default\n"
    "                      chamfer=1,quadric=1); unnamed terms are 0\n"
    "  --epochs E          epochs to train (default 100); with --time-budget, the most\n"
    "  --time-budget T     train as many epochs as fit T (90s, 6m, 1h30m) on this machine: after the\n"
    "                      first epoch the count is fixed from how long loading and that epoch took, and\n"
    "                      written into config.json (and printed), so the run is an ordinary one: the same\n"
    "                      flags with --epochs N give the same bytes. One process only (not qloss-mpi)\n"
    "  --batch B           batch size (default 16; a last batch of 1 is skipped: BatchNorm needs 2)\n"
    "  --lr LR             Adam learning rate (default 1e-4 with the quadric loss, else 1e-3, as the paper)\n"
    "  --lr-step S|P%      multiply the lr by --lr-decay every S epochs (default 100), or every P %% of the\n"
    "                      epochs (e.g. 80%%: one drop at 80 %%; with --time-budget, of the count chosen)\n"
    "  --lr-decay G        (default 0.8)\n"
    "  --weight-decay W    Adam's L2 penalty (default 0)\n"
    "  --augment           the paper's augmentation: each shape 4x per epoch, scaled / rotated / both / as is\n"
    "  --reduction R       paper (sum over points, mean over the batch; default) or mean\n"
    "  --l1-reduction R    the l1 term's: same (as --reduction; default) or mean (mean over points and\n"
    "                      batch, as the paper code's l1_loss with its default average=True)\n"
    "  --normals W         vertex normals of the normal loss: area (area-weighted; default) or uniform\n"
    "                      (mean of the unit face normals: the paper code's)\n"
    "  --init I            paper (N(0, 0.02) convolutions; default) or pytorch\n"
    "  --bn-stats S        BatchNorm running statistics for test evaluation and checkpoints: ema (PyTorch's\n"
    "                      moving average, momentum 0.1; default) or recompute (recomputed for each epoch's\n"
    "                      final weights over up to 64 train shapes, as torch.optim.swa_utils.update_bn;\n"
    "                      the trained weights are the same, eval outputs no longer lag them)\n"
    "  --k K, --latent L, --patches P, --points N   override the preset's kNN size, latent size,\n"
    "                      AtlasNet patches and output points\n"
    "  --embedding E       override the preset's width of the encoder's last conv (before the max over points)\n"
    "  --encoder-points M  the encoder sees M of each shape's points (default: all): a fresh random subset\n"
    "                      per shape and step in training, a fixed evenly strided one in eval; the losses\n"
    "                      still use every point. Fewer points train faster (the kNN costs N^2)\n"
    "  --seed S            every random draw follows from it (default 1)\n"
    "  --init-from DIR     start from a trained model's weights instead of a random init: a run folder or\n"
    "                      a model folder (qloss export; data/models/lite). Its settings must give the\n"
    "                      same model (preset, k, widths, latent, patches, points); the rest is this run's\n"
    "  --threads T         OpenMP threads (default: all cores); results do not depend on it\n"
    "  --kernels K         plain: the model as the papers write it, from core's primitive ops — what\n"
    "                      docs/READING.md follows; 30 (lite) to 60 (paper) times slower a step\n"
    "                      (qloss bench --kernels plain, 2 threads, docs/performance.md);\n"
    "                      fast (default): the fused kernels of nn/fast/, the same model to rounding.\n"
    "                      Each tier is deterministic; a run keeps its tier (config.json)\n"
    "  --checkpoint-every T  save last.safetensors mid-epoch too, at most every T (90s, 10m, 1h; 0: after\n"
    "                      every step; off: at epoch ends and stops only). Default 10m: a crash or kill -9\n"
    "                      loses at most 10 minutes of training, for one checkpoint write per 10 minutes\n"
    "                      (the paper preset's 0.53 GB took 6 s on a loaded 2-core machine, 1 %% of 10 minutes;\n"
    "                      the lite preset's 10 MB 0.2 s). Under qloss-mpi rank 0 writes, the others wait.\n"
    "                      It changes when last.safetensors is written, never what is trained\n"
    "  --out RUN_DIR       where to write (default runs/train); must not hold a run already\n"
    "  --resume RUN_DIR    continue an interrupted run exactly where it stopped\n\n"
    "RUN_DIR gets config.json, metrics.csv (per epoch: lr, train and test loss per term),\n"
    "timing.csv and last.safetensors (the model after the last epoch: every command uses it; no\n"
    "\"best\" epoch is picked by the test loss). Ctrl-C, SIGTERM (kill, Slurm's scancel and time limit,\n"
    "docker stop, a preemption) and SIGUSR1 (Slurm's --signal) let the step in flight finish, save\n"
    "last.safetensors, print how to continue and exit with 128 + the signal (130, 143, 138); a second\n"
    "signal ends the process at once. --resume then continues bit-identically to a run never\n"
    "interrupted, as it does from a --checkpoint-every checkpoint. Every file is\n"
    "written atomically, so a run killed at any moment (a crash, kill -9, a power cut) resumes the same\n"
    "way from its last checkpoint. A NaN or Inf in a loss term, a gradient or a parameter stops\n"
    "training (exit code 1) with a message naming the step and the term or parameter; no checkpoint\n"
    "of the poisoned model is written. A file that cannot be written (disk full, ...) stops training\n"
    "(exit code 1) naming it and the reason; the previous checkpoint stays whole for --resume. While\n"
    "training runs RUN_DIR is locked (RUN_DIR/.lock): a second train on it refuses to start.\n\n"
    "Under mpirun, qloss-mpi train shards every batch over the ranks (the README's \"Training on several\n"
    "machines\"): --batch is the global batch, of any size at any rank count, and the run is byte-\n"
    "identical to one process's (checkpoints, metrics.csv); DIR and RUN_DIR must be readable by every\n"
    "rank; rank 0 alone writes RUN_DIR and evaluates the test split. A signal to any rank stops every\n"
    "rank after the same step, and rank 0 saves.\n";

static TrainConfig config_from_flags(Args& a) {
  TrainConfig c;
  const std::string data = a.text("data", "");  // required: checked after Args::finish, so unknown flags come first
  if (!data.empty()) {
    std::vector<std::string> folders = comma_list(data, "data");
    c.data = folders[0];
    c.more_data.assign(folders.begin() + 1, folders.end());
  }
  const std::string preset = a.text("preset", "lite");
  if (preset != "lite" && preset != "paper") throw UsageError("--preset must be lite or paper, got '" + preset + "'");
  c.model = model_preset(preset);
  c.model.k = a.integer("k", c.model.k, 1, 1000);
  c.model.latent = a.integer("latent", c.model.latent, 2, 1 << 16);
  c.model.patches = a.integer("patches", c.model.patches, 1, 10000);
  c.model.points = a.integer("points", c.model.points, 1, 1 << 22);
  c.model.embedding = a.integer("embedding", c.model.embedding, 1, 1 << 16);
  c.model.encoder_points = a.integer("encoder-points", 0, 1, 1 << 22);
  if (c.model.encoder_points > 0 && c.model.encoder_points <= c.model.k)
    throw UsageError("--encoder-points (" + std::to_string(c.model.encoder_points) + ") must exceed k (" +
                     std::to_string(c.model.k) + "): each point needs k neighbours");
  if (c.model.points % c.model.patches)
    throw UsageError("--points (" + std::to_string(c.model.points) + ") must be a multiple of --patches (" +
                     std::to_string(c.model.patches) + ")");
  try {
    c.weights = parse_loss_weights(a.text("loss", "chamfer=1,quadric=1"));
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  c.time_budget = duration_flag(a.text("time-budget", ""), "--time-budget", 1.0);
  c.epochs = a.integer("epochs", c.time_budget > 0 ? 1000000 : 100, c.time_budget > 0 ? 1 : 0, 1000000);
  c.batch = a.integer("batch", 16, 2, 100000);
  c.lr = a.real("lr", c.weights.quadric != 0.0 ? 1e-4 : 1e-3, 1e-12, 10.0);
  const std::string lr_step = a.text("lr-step", "100");
  if (!lr_step.empty() && lr_step.back() == '%') {  // a share of the epochs, e.g. 80%
    char* end = nullptr;
    const double percent = std::strtod(lr_step.c_str(), &end);
    if (end != lr_step.c_str() + lr_step.size() - 1 || !(percent > 0 && percent <= 100))
      throw UsageError("--lr-step P% needs 0 < P <= 100, got '" + lr_step + "'");
    c.lr_step_fraction = percent / 100.0;
    c.lr_step = std::max<int64_t>(1, std::llround(c.lr_step_fraction * double(c.epochs)));
    if (c.time_budget == 0) c.lr_step_fraction = 0;  // the epochs are known: lr_step is fixed now
  } else {
    c.lr_step = a.integer("lr-step", 100, 1, 1000000);
  }
  c.lr_decay = a.real("lr-decay", 0.8, 0.0, 1.0);
  c.weight_decay = a.real("weight-decay", 0.0, 0.0, 10.0);
  c.augment = a.flag("augment");
  const std::string reduction = a.text("reduction", "paper");
  if (reduction != "paper" && reduction != "mean") throw UsageError("--reduction must be paper or mean");
  c.reduction = reduction == "mean" ? Reduction::Mean : Reduction::PaperSum;
  const std::string l1 = a.text("l1-reduction", "same");
  if (l1 != "same" && l1 != "mean") throw UsageError("--l1-reduction must be same or mean, got '" + l1 + "'");
  if (l1 == "mean") c.l1_reduction = Reduction::Mean;
  const std::string normals = a.text("normals", "area");
  if (normals != "area" && normals != "uniform") throw UsageError("--normals must be area or uniform, got '" + normals + "'");
  c.normals = normals == "uniform" ? NormalWeighting::Uniform : NormalWeighting::Area;
  c.init = a.text("init", "paper");
  if (c.init != "paper" && c.init != "pytorch") throw UsageError("--init must be paper or pytorch");
  c.bn_stats = a.text("bn-stats", "ema");
  if (c.bn_stats != "ema" && c.bn_stats != "recompute") throw UsageError("--bn-stats must be ema or recompute");
  c.seed = a.integer("seed", 1, 0, std::numeric_limits<int64_t>::max());
  c.kernels = kernels_flag(a);
  c.init_from = a.text("init-from", "");
  c.out = a.text("out", "runs/train");
  return c;
}

// Testing only: --inject-nan loss|grad|param@STEP (see tools/train/inject_nan.h), e.g. "grad@5".
static std::pair<InjectNan, int64_t> inject_nan_flag(const std::string& spec) {
  if (spec.empty()) return {InjectNan::None, 0};
  const size_t at = spec.find('@');
  const std::string what = spec.substr(0, at);
  const InjectNan kind = what == "loss" ? InjectNan::Loss : what == "grad" ? InjectNan::Grad
                         : what == "param" ? InjectNan::Param : InjectNan::None;
  size_t used = 0;
  long long step = 0;
  try {
    if (at != std::string::npos) step = std::stoll(spec.substr(at + 1), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (kind == InjectNan::None || used == 0 || at + 1 + used != spec.size() || step < 1)
    throw UsageError("--inject-nan must be loss@STEP, grad@STEP or param@STEP with STEP >= 1, got '" + spec + "'");
  return {kind, step};
}

static int train_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kTrainHelp, kTrainUsage);
    return 0;
  }
  bool resume = a.has("resume");
  const bool writer = batch_comm().rank() == 0;
  TrainConfig c;
  std::optional<FolderLock> lock;  // the run folder's, held until training ends (core/io/folder_lock.h)
  // Every flag is read before anything is checked or touched, so a misspelt one is reported first.
  std::string dir;
  int64_t epochs = -1;
  if (resume) {
    dir = a.text("resume", "");
    epochs = a.integer("epochs", -1, 0, 1000000);
  } else {
    c = config_from_flags(a);
  }
  const int64_t threads = a.integer("threads", num_threads(), 1, 1024);
  const std::string checkpoint_every = a.text("checkpoint-every", "");  // "": the default, or config.json's
  const double every = checkpoint_every_flag(checkpoint_every);
  const int64_t stop_after_steps = a.integer("stop-after-steps", 0, 0, std::numeric_limits<int64_t>::max());
  const auto [inject, inject_step] = inject_nan_flag(a.text("inject-nan", ""));
  // After every flag: "--augment word" gives the word back as a positional.
  if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
  if (resume) {
    try {
      a.finish();
    } catch (const UsageError& e) {
      throw UsageError(std::string(e.what()) + " (with --resume only --epochs, --threads and --checkpoint-every may be given)");
    }
    const fs::path cfg = fs::path(dir) / "config.json";
    if (!fs::exists(cfg)) throw Error(cfg.string() + ": no such file (is " + dir + " a run folder of qloss train?)");
    if (writer) lock.emplace(dir, false);
    c = load_config(cfg.string());
    c.out = dir;
    if (epochs >= 0) c.epochs = epochs;
    if (!fs::exists(fs::path(dir) / "last.safetensors")) {
      // Killed before its first checkpoint (written before the first step): nothing to lose, start it.
      if (fs::exists(fs::path(dir) / "metrics.csv")) throw Error(dir + ": no last.safetensors to resume from");
      resume = false;
    }
  } else {
    a.finish();
    if (c.data.empty()) throw UsageError("--data DIR is required (a folder made by qloss prep)");
    check_dataset_readable(c.data);  // an unreadable --data fails here, before anything is written
    if (!c.init_from.empty()) checkpoint_of(c.init_from);  // so does a missing --init-from
    if (writer) {  // under mpirun, rank 0 alone holds and writes RUN_DIR
      lock.emplace(c.out, true);  // creates --out; a second writer, or a folder that cannot be written, stops here
      if (fs::exists(fs::path(c.out) / "last.safetensors") || fs::exists(fs::path(c.out) / "metrics.csv"))
        throw Error(c.out + " holds a run already: continue it with --resume " + c.out + ", or choose another --out");
    }
  }
  // Under mpirun: every rank has decided whether it resumes before rank 0 writes anything (this
  // sum is also the barrier), and they must agree.
  if (batch_comm().size() > 1) {
    double resuming = resume ? 1.0 : 0.0;
    batch_comm().sum(&resuming, 1);
    if (resuming != 0.0 && resuming != double(batch_comm().size()))
      throw Error(c.out + ": the ranks disagree on whether there is a checkpoint to resume from (every rank must "
                  "see the same RUN_DIR)");
  }
  c.threads = threads;
  if (!checkpoint_every.empty()) c.checkpoint_every = every;
  c.stop_after_steps = stop_after_steps;
  c.inject_nan = inject;
  c.inject_nan_step = inject_step;
  return run_training(c, resume);
}

const Command kTrainCommand{"train", kTrainUsage, "train the auto-encoder on a prepared dataset", train_command};

}  // namespace qloss
