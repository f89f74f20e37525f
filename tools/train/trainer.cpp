// trainer.cpp: the loop — epochs of batches, one train_step each, then the test loss, metrics.csv
// and a checkpoint; mid-epoch checkpoints (--checkpoint-every); Ctrl-C, SIGTERM and SIGUSR1 save a
// checkpoint and stop (trainer.h).
#include "tools/train/trainer.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "core/batch_comm.h"
#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/file_bytes.h"
#include "core/parallel.h"
#include "nn/adam.h"
#include "nn/checkpoint.h"
#include "tools/train/augment.h"
#include "tools/train/progress.h"
#include "tools/train/shard.h"
#include "tools/train/stop_signals.h"
#include "tools/train/train_data.h"
#include "tools/train/train_step.h"
#include "tools/train/trained_model.h"

namespace qloss {

namespace fs = std::filesystem;

static const std::string& metadata(const std::map<std::string, std::string>& meta, const std::string& key) {
  auto it = meta.find(key);
  QLOSS_CHECK(it != meta.end(), "checkpoint metadata has no '", key, "'");
  return it->second;
}

int run_training(const TrainConfig& config, bool resume) {
  const auto started = std::chrono::steady_clock::now();
  TrainConfig c = config;  // --time-budget changes epochs and lr_step once, after the first epoch
  set_num_threads(int(c.threads));
  if (c.time_budget > 0 && batch_comm().size() > 1)
    throw UsageError("--time-budget runs in one process: give qloss-mpi --epochs instead");
  QLOSS_CHECK(c.kernels == Kernels::fast || batch_comm().size() == 1,
              "the plain kernels run in one process: qloss-mpi trains with --kernels fast");
  set_kernels(c.kernels);
  const fs::path run(c.out);
  const TrainData d = load_train_data(c);
  const int rank = batch_comm().rank(), ranks = batch_comm().size();
  const bool writer = rank == 0;  // rank 0 alone writes files and progress; alone evaluates
  note_shards(c.batch, int64_t(d.train.size()) * (c.augment ? 4 : 1), ranks);
  AutoEncoder model(c.model);
  init_model(model, c);
  if (!resume && !c.init_from.empty()) {  // fine-tuning: a trained model's weights and BatchNorm statistics
    const std::string from = checkpoint_of(c.init_from);
    load_checkpoint(from, model, nullptr);
    if (writer) std::fprintf(stderr, "starting from the weights of %s\n", from.c_str());
  }
  Adam opt(model.named_parameters(), AdamOptions{c.lr, 0.9, 0.999, 1e-8, c.weight_decay});

  int64_t epoch = 0, position = 0, global_step = 0;
  LossSums train_sums;
  if (resume) {
    const auto meta = load_checkpoint((run / "last.safetensors").string(), model, &opt);
    epoch = std::stoll(metadata(meta, "epoch"));
    position = std::stoll(metadata(meta, "position"));
    global_step = std::stoll(metadata(meta, "global_step"));
    train_sums = LossSums::decode(metadata(meta, "train_sums"));
    if (writer)
      std::fprintf(stderr, "resuming %s at epoch %lld, batch %lld\n", c.out.c_str(), (long long)epoch + 1,
                   (long long)position + 1);
  }
  // On --resume the settings are config.json's but for --epochs and --checkpoint-every: when one
  // changed, config.json is written again, so it always names the epochs the run is trained to.
  const std::string config_path = (run / "config.json").string();
  const std::string config_text = config_to_json(c);
  if (writer && (!resume || read_file_bytes(config_path) != config_text)) write_file_atomically(config_path, config_text);
  // Rows of epochs after the checkpoint's (written before a kill came) are dropped.
  std::string metrics = first_rows(run / "metrics.csv", epoch, csv_header(c.weights), true);
  std::string timing = first_rows(run / "timing.csv", epoch, "epoch,seconds,shapes_per_second\n", false);
  // A checkpoint records where training continues: epoch `at_epoch`, batch `at_position`.
  const fs::path last_path = run / "last.safetensors";
  auto last_saved = std::chrono::steady_clock::now();  // for --checkpoint-every
  auto save = [&](int64_t at_epoch, int64_t at_position, int64_t at_step) {
    if (!writer) return;
    last_saved = std::chrono::steady_clock::now();
    save_checkpoint(last_path.string(), model, &opt,
                    {{"epoch", std::to_string(at_epoch)}, {"position", std::to_string(at_position)},
                     {"global_step", std::to_string(at_step)}, {"train_sums", train_sums.encode()},
                     {"qloss_version", QLOSS_VERSION}});
  };

  // A stop: a signal's or --stop-after-steps' (as Ctrl-C) on this rank; agreed by every rank
  // (any_rank_stops) after each step and before each epoch, then the line saying how to go on.
  int64_t steps_here = 0;
  auto asked_to_stop = [&] {
    if (StopSignals::caught()) return StopSignals::caught();
    return c.stop_after_steps > 0 && steps_here >= c.stop_after_steps ? SIGINT : 0;
  };
  auto stopped = [&](int signal) {
    double saved = 0.0;  // the other ranks wait for rank 0's checkpoint: mpirun ends a job when a rank exits non-zero
    if (ranks > 1) batch_comm().sum(&saved, 1);
    if (writer)
      std::fprintf(stderr, "\n%s: saved %s; continue with: qloss train --resume %s%s\n", signal_name(signal),
                   last_path.c_str(), c.out.c_str(),
                   ranks > 1 ? (" (or on any number of ranks R: mpirun -n R qloss-mpi train --resume " + c.out + ")").c_str() : "");
    return 128 + signal;
  };

  if (!resume) save(0, 0, 0);  // so that --resume works from the first step
  if (writer) {
    write_file_atomically((run / "metrics.csv").string(), metrics);
    write_file_atomically((run / "timing.csv").string(), timing);
  }

  const StopSignals signals;
  const double setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  model.train();
  for (; epoch < c.epochs; ++epoch) {
    // A signal that came during the last epoch's test pass and checkpoint (or loading) stops here.
    if (const int signal = any_rank_stops(asked_to_stop())) return stopped(signal);
    opt.options.lr = step_lr(c.lr, epoch, c.lr_step, c.lr_decay);
    const std::vector<Variant> order = epoch_order(int64_t(d.train.size()), c.augment, Rng(uint64_t(c.seed), 2).split(uint64_t(epoch)));
    const int64_t batches = int64_t(order.size()) / c.batch + (int64_t(order.size()) % c.batch > 1 ? 1 : 0);
    Progress bar(batches, "batches");
    LossValues last;
    for (; position < batches; ++position, ++global_step) {
      // This rank's shapes of the batch, augmented (the whole batch with one rank).
      const int64_t first = position * c.batch, end = std::min<int64_t>(int64_t(order.size()), first + c.batch);
      const Shard mine = shard_of(end - first, rank, ranks);
      const LossTargets t = train_batch(d, c, order, epoch, first + mine.lo, first + mine.hi);
      Rng uv = Rng(uint64_t(c.seed), 4).split(uint64_t(global_step));
      const std::string where = "epoch " + std::to_string(epoch + 1) + ", batch " + std::to_string(position + 1);
      const BatchShard shard{mine.lo, ranks > 1 ? end - first : 0};
      {
        const NanFault fault(c.inject_nan_step == global_step + 1 ? c.inject_nan : InjectNan::None);  // testing
        last = train_step(model, opt, t, uv, StepLoss{c.weights, c.reduction, c.l1_reduction, where, shard});
      }
      ++steps_here;
      const int stop = any_rank_stops(asked_to_stop());
      train_sums.add(last, last.total.item(), end - first);
      if (writer)
        bar.update(position + 1, loss_text(train_sums, last) + "  " +
                                     std::to_string(int(double(end) / bar.elapsed())) + " shapes/s",
                   std::max<int64_t>(1, batches / 4));
      if (stop) {
        save(epoch, position + 1, global_step + 1);
        return stopped(stop);
      }
      // --checkpoint-every: mid-epoch, as a stop saves (the epoch's last step is saved at its end).
      if (c.checkpoint_every >= 0 && position + 1 < batches &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - last_saved).count() >= c.checkpoint_every)
        save(epoch, position + 1, global_step + 1);
    }
    position = 0;
    if (!writer) {  // the other ranks go on to the next epoch and wait there for rank 0
      train_sums = LossSums();
      continue;
    }
    // The epoch's records: the test loss, metrics.csv and timing.csv, then the checkpoint.
    const LocalPass alone;  // rank 0 alone, on whole batches
    if (c.bn_stats == "recompute") recompute_bn(model, d, c);
    const LossSums test = test_loss(model, d, c);
    metrics += metrics_row(epoch + 1, opt.options.lr, train_sums, test);
    write_file_atomically((run / "metrics.csv").string(), metrics);
    timing += timing_row(epoch + 1, bar.elapsed(), train_sums.count);
    write_file_atomically((run / "timing.csv").string(), timing);
    bar.finish("train " + loss_text(train_sums, last) + (test.count > 0 ? " | test " + loss_text(test, last) : ""));
    train_sums = LossSums();
    save(epoch + 1, 0, global_step);
    if (c.time_budget > 0) {  // the first epoch: fix the count (the bar timed its test loss and checkpoint too)
      const double took = bar.elapsed() * double(batches) / double(std::max<int64_t>(1, steps_here));
      settle_time_budget(c, setup_seconds, epoch + 1, took);
      write_file_atomically(config_path, config_to_json(c));
    }
    if (c.on_epoch) c.on_epoch(epoch + 1, bar.elapsed());
  }
  if (writer) std::fprintf(stderr, "done: %s (metrics.csv, last.safetensors)\n", c.out.c_str());
  return 0;
}

}  // namespace qloss
