// trainer.cpp: epochs, steps, evaluation, checkpoints, metrics, Ctrl-C.
#include "tools/train/trainer.h"

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/autograd.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/io/file_bytes.h"
#include "nn/adam.h"
#include "core/batch_comm.h"
#include "nn/checkpoint.h"
#include "nn/layers.h"
#include "nn/update_bn.h"
#include "tools/train/augment.h"
#include "tools/train/batch.h"
#include "tools/train/progress.h"
#include "tools/train/sample.h"
#include "tools/train/train_step.h"

namespace qloss {

namespace fs = std::filesystem;

static std::atomic<bool> g_interrupted{false};

static void on_sigint(int) {
  g_interrupted = true;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

// Exact text for a double (hex float), so checkpoints restore sums bit for bit.
static std::string exact(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

static const std::string& metadata(const std::map<std::string, std::string>& meta, const std::string& key) {
  auto it = meta.find(key);
  QLOSS_CHECK(it != meta.end(), "checkpoint metadata has no '", key, "'");
  return it->second;
}

// Running sums of loss values over the samples of an epoch: [total, term 0, term 1, ...].
struct LossSums {
  std::vector<double> sum;
  double count = 0.0;

  void add(const LossValues& v, double weight_of_total, int64_t samples) {
    if (sum.empty()) sum.assign(v.terms.size() + 1, 0.0);
    sum[0] += weight_of_total * double(samples);
    for (size_t i = 0; i < v.terms.size(); ++i) sum[i + 1] += double(v.terms[i].second) * double(samples);
    count += double(samples);
  }
  double mean(size_t i) const { return count > 0 ? sum[i] / count : std::nan(""); }
  std::string encode() const {
    std::string s = exact(count);
    for (double x : sum) s.append(" ").append(exact(x));  // not " " + ...: GCC 12's -Wrestrict false alarm
    return s;
  }
  static LossSums decode(const std::string& text) {
    std::istringstream in(text);
    LossSums l;
    std::string word;
    if (in >> word) l.count = std::strtod(word.c_str(), nullptr);
    while (in >> word) l.sum.push_back(std::strtod(word.c_str(), nullptr));
    return l;
  }
};

struct Data {
  std::vector<Sample> train, test;
  std::vector<MeshTopology> train_topology, test_topology;
};

// A dataset that does not fit the flags (no samples, too few, fewer vertices than k) is a usage
// error (exit 2); a damaged sample file is a failure (exit 1).
std::vector<std::string> data_folders(const TrainConfig& c) {
  std::vector<std::string> all{c.data};
  all.insert(all.end(), c.more_data.begin(), c.more_data.end());
  return all;
}

// Several folders: their splits in the order given, every sample with the first one's vertex count.
static Data load_data(const TrainConfig& c) {
  Data d;
  const std::vector<std::string> folders = data_folders(c);
  for (const std::string& dir : folders) {
    check_dataset_readable(dir);
    if (!fs::exists(fs::path(dir) / "train.txt"))
      throw UsageError(dir + ": no train.txt (is it a dataset folder made by qloss prep?)");
    const int64_t vertices = d.train.empty() ? 0 : d.train[0].V.rows();
    for (Sample& s : load_split(dir, "train", vertices)) d.train.push_back(std::move(s));
  }
  const std::string what = folders.size() == 1 ? c.data : c.data + " and " + std::to_string(folders.size() - 1) + " more";
  if (d.train.size() < 2)
    throw UsageError(what + ": the train split has " + std::to_string(d.train.size()) +
                     " samples; training needs at least 2 (BatchNorm needs a batch of 2)");
  for (const std::string& dir : folders)
    if (fs::exists(fs::path(dir) / "test.txt"))
      for (Sample& s : load_split(dir, "test", d.train[0].V.rows())) d.test.push_back(std::move(s));
  check_vertices_for_k(what, d.train[0].V.rows(), c.model.k);
  for (const Sample& s : d.train) d.train_topology.push_back(mesh_topology(s.F, s.V.rows()));
  for (const Sample& s : d.test) d.test_topology.push_back(mesh_topology(s.F, s.V.rows()));
  return d;
}

static LossSums evaluate(AutoEncoder& model, const Data& d, const TrainConfig& c) {
  LossSums sums;
  model.eval();
  NoGradGuard no_grad;
  for (size_t i = 0; i < d.test.size(); i += size_t(c.batch)) {
    std::vector<MeshBatchItem> items;
    for (size_t j = i; j < std::min(d.test.size(), i + size_t(c.batch)); ++j)
      items.push_back({&d.test[j].V, &d.test[j].F, &d.test_topology[j]});
    const LossTargets t = make_targets(items, c.normals);
    const LossValues v =
        checked_loss(model.forward(t.points, nullptr), t, StepLoss{c.weights, c.reduction, c.l1_reduction, "test evaluation", {}});
    sums.add(v, v.total.item(), int64_t(items.size()));
  }
  model.train();
  return sums;
}

// --bn-stats recompute: BatchNorm's running statistics for the current weights (nn/update_bn.h),
// from up to 64 train shapes spread evenly over the split, as is (no augmentation), in shapes /
// batch batches (rounded down, at least 1) of equal size but for the last, with eval's inputs: the
// decoder's regular uv grid and the encoder's fixed point subset. Only the points are needed.
static void recompute_bn(AutoEncoder& model, const Data& d, const TrainConfig& c) {
  const int64_t n = int64_t(d.train.size()), shapes = std::min<int64_t>(n, 64);
  if (shapes < 2) return;
  std::vector<size_t> pick;
  for (int64_t i = 0; i < shapes; ++i) pick.push_back(size_t(i * n / shapes));
  const int64_t batches = std::max<int64_t>(1, shapes / c.batch), per = (shapes + batches - 1) / batches;
  update_bn_statistics(model, batches, [&](int64_t t) {
    std::vector<MeshBatchItem> items;
    for (int64_t k = t * per; k < std::min(shapes, (t + 1) * per); ++k)
      items.push_back({&d.train[pick[size_t(k)]].V, &d.train[pick[size_t(k)]].F, &d.train_topology[pick[size_t(k)]]});
    model.forward(make_points(items), nullptr);
  });
}

static std::string csv_header(const LossWeights& w) {
  std::vector<std::string> terms;
  for (const auto& [name, weight] : std::vector<std::pair<std::string, double>>{
           {"chamfer", w.chamfer}, {"quadric", w.quadric}, {"surface", w.surface}, {"normal", w.normal}, {"l1", w.l1}})
    if (weight != 0.0) terms.push_back(name);
  std::string h = "epoch,lr";
  for (const char* split : {"train", "test"}) {
    h += std::string(",") + split + "_loss";
    for (const std::string& t : terms) h += std::string(",") + split + "_" + t;
  }
  return h + "\n";
}

static std::string csv_values(const LossSums& s, size_t terms) {
  std::string out;
  char buf[32];
  for (size_t i = 0; i <= terms; ++i) {
    std::snprintf(buf, sizeof buf, ",%.9g", s.count > 0 ? s.mean(i) : std::nan(""));
    out += s.count > 0 ? buf : ",";
  }
  return out;
}

// `header` and the first `rows` rows of the CSV file at path (a missing file has none). With
// `strict`, fewer rows than that is an error: the file lost epochs that the checkpoint has.
static std::string first_rows(const fs::path& path, int64_t rows, const std::string& header, bool strict) {
  std::ifstream in(path);
  std::string text = header, line;
  int64_t kept = 0;
  if (in) std::getline(in, line);  // the header, as written
  while (kept < rows && std::getline(in, line)) {
    text += line + "\n";
    ++kept;
  }
  QLOSS_CHECK(!strict || kept == rows, path.string(), ": has ", kept, " epochs, but last.safetensors is at epoch ", rows,
              " (was the file edited?)");
  return text;
}

// SIGINT asks for a checkpoint and a clean stop while training runs; the default action after.
struct SigintGuard {
  SigintGuard() {
    g_interrupted = false;
    std::signal(SIGINT, on_sigint);
  }
  ~SigintGuard() { std::signal(SIGINT, SIG_DFL); }
};

static std::string loss_text(const LossSums& s, const LossValues& names) {
  std::string out;
  char buf[64];
  for (size_t i = 0; i < names.terms.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%s %.5g", i ? " " : "", names.terms[i].first.c_str(), s.mean(i + 1));
    out += buf;
  }
  return out;
}

// The model run_training starts from: the same seed streams and init scheme.
static void init_model(AutoEncoder& model, const TrainConfig& c) {
  Rng init_rng(uint64_t(c.seed), 1);
  init_parameters(model, c.init == "pytorch" ? InitScheme::PyTorch : InitScheme::Paper, init_rng);
}

std::vector<std::pair<std::string, double>> initial_loss_terms(const TrainConfig& c) {
  set_num_threads(int(c.threads));
  const Data d = load_data(c);
  AutoEncoder model(c.model);
  init_model(model, c);
  model.train();
  NoGradGuard no_grad;
  const std::vector<Variant> order = epoch_order(int64_t(d.train.size()), false, Rng(uint64_t(c.seed), 2).split(0));
  LossSums sums;
  LossValues last;
  for (size_t first = 0; first + 1 < order.size(); first += size_t(c.batch)) {  // a last batch of 1 is skipped
    std::vector<MeshBatchItem> items;
    for (size_t k = first; k < std::min(order.size(), first + size_t(c.batch)); ++k) {
      const size_t s = size_t(order[k].sample);
      items.push_back({&d.train[s].V, &d.train[s].F, &d.train_topology[s]});
    }
    const LossTargets t = make_targets(items);
    Rng uv = Rng(uint64_t(c.seed), 4).split(uint64_t(first / size_t(c.batch)));
    last = checked_loss(model.forward(t.points, &uv), t, StepLoss{c.weights, c.reduction, std::nullopt, "calibration", {}});
    sums.add(last, last.total.item(), int64_t(items.size()));
  }
  std::vector<std::pair<std::string, double>> out;
  for (size_t i = 0; i < last.terms.size(); ++i) out.push_back({last.terms[i].first, sums.mean(i + 1)});
  return out;
}

// Data-parallel training (core/batch_comm.h, R ranks): rank r trains on shapes [lo, hi) of each
// global batch of m shapes, lo = r m / R, hi = (r + 1) m / R — equal shards of B / R (B % R == 0),
// and of a shorter last batch as even as they can be. Every rank needs at least one shape.
struct Shard {
  int64_t lo, hi;
};

static Shard shard_of(int64_t m, int rank, int ranks) { return {rank * m / ranks, (rank + 1) * m / ranks}; }

static void check_shards(const TrainConfig& c, const Data& d, int ranks) {
  if (ranks == 1) return;
  if (c.batch % ranks)
    throw UsageError("--batch " + std::to_string(c.batch) + " is not a multiple of the " + std::to_string(ranks) +
                     " ranks: each rank trains on an equal shard of every batch");
  const int64_t shapes = int64_t(d.train.size()) * (c.augment ? 4 : 1), last = shapes % c.batch;
  if (last > 1 && last < ranks)
    throw UsageError("the train split's last batch of an epoch has " + std::to_string(last) + " shapes, fewer than the " +
                     std::to_string(ranks) + " ranks; choose another --batch or fewer ranks");
}

// Whether any rank was asked to stop (Ctrl-C, --stop-after-steps): all stop at the same step. (The
// loss values need no sum: every rank's are the whole batch's, core's batch_mean.)
static bool any_rank_stops(bool stop) {
  double flag = stop ? 1.0 : 0.0;
  if (batch_comm().size() > 1) batch_comm().sum(&flag, 1);
  return flag > 0.0;
}

int run_training(const TrainConfig& c, bool resume) {
  set_num_threads(int(c.threads));
  QLOSS_CHECK(c.kernels == Kernels::fast || batch_comm().size() == 1,
              "the plain kernels run in one process: qloss-mpi trains with --kernels fast");
  set_kernels(c.kernels);
  const fs::path run(c.out);
  const Data d = load_data(c);
  const int rank = batch_comm().rank(), ranks = batch_comm().size();
  const bool writer = rank == 0;  // rank 0 alone writes files and progress; alone evaluates
  check_shards(c, d, ranks);
  AutoEncoder model(c.model);
  init_model(model, c);
  Adam opt(model.named_parameters(), AdamOptions{c.lr, 0.9, 0.999, 1e-8, c.weight_decay});

  int64_t epoch = 0, position = 0, global_step = 0;
  double best = std::numeric_limits<double>::infinity();
  LossSums train_sums;
  if (resume) {
    const auto meta = load_checkpoint((run / "last.safetensors").string(), model, &opt);
    epoch = std::stoll(metadata(meta, "epoch"));
    position = std::stoll(metadata(meta, "position"));
    global_step = std::stoll(metadata(meta, "global_step"));
    best = std::strtod(metadata(meta, "best").c_str(), nullptr);
    train_sums = LossSums::decode(metadata(meta, "train_sums"));
    if (writer)
      std::fprintf(stderr, "resuming %s at epoch %lld, batch %lld\n", c.out.c_str(), (long long)epoch + 1,
                   (long long)position + 1);
  }
  // On --resume the settings are config.json's but for --epochs: when that changed, config.json is
  // written again, so it always names the epochs the run is trained to.
  const std::string config = config_to_json(c), config_path = (run / "config.json").string();
  if (writer && (!resume || read_file_bytes(config_path) != config)) write_file_atomically(config_path, config);
  // Rows of epochs after the checkpoint's (written before a kill came) are dropped.
  std::string metrics = first_rows(run / "metrics.csv", epoch, csv_header(c.weights), true);
  std::string timing = first_rows(run / "timing.csv", epoch, "epoch,seconds,shapes_per_second\n", false);
  // A checkpoint records where training continues: epoch `at_epoch`, batch `at_position`.
  auto save = [&](const fs::path& path, int64_t at_epoch, int64_t at_position, int64_t at_step) {
    if (!writer) return;
    save_checkpoint(path.string(), model, &opt,
                    {{"epoch", std::to_string(at_epoch)}, {"position", std::to_string(at_position)},
                     {"global_step", std::to_string(at_step)}, {"best", exact(best)},
                     {"train_sums", train_sums.encode()}, {"qloss_version", QLOSS_VERSION}});
  };

  if (!resume) save(run / "last.safetensors", 0, 0, 0);  // so that --resume works from the first step
  if (writer) {
    write_file_atomically((run / "metrics.csv").string(), metrics);
    write_file_atomically((run / "timing.csv").string(), timing);
  }

  const SigintGuard sigint;
  int64_t steps_here = 0;
  model.train();
  for (; epoch < c.epochs; ++epoch) {
    opt.options.lr = step_lr(c.lr, epoch, c.lr_step, c.lr_decay);
    const std::vector<Variant> order = epoch_order(int64_t(d.train.size()), c.augment, Rng(uint64_t(c.seed), 2).split(uint64_t(epoch)));
    const int64_t batches = int64_t(order.size()) / c.batch + (int64_t(order.size()) % c.batch > 1 ? 1 : 0);
    Progress bar(batches, "batches");
    LossValues last;
    for (; position < batches; ++position, ++global_step) {
      std::vector<MatrixX3d> V;
      std::vector<MeshBatchItem> items;
      const int64_t first = position * c.batch, end = std::min<int64_t>(int64_t(order.size()), first + c.batch);
      const Shard mine = shard_of(end - first, rank, ranks);  // the whole batch with one rank
      const BatchShard shard{mine.lo, ranks > 1 ? end - first : 0};
      for (int64_t k = first + mine.lo; k < first + mine.hi; ++k) {
        Rng aug = Rng(uint64_t(c.seed), 3).split((uint64_t(epoch) << 32) | uint64_t(k));
        V.push_back(c.augment ? augment_vertices(d.train[size_t(order[size_t(k)].sample)].V, order[size_t(k)], aug)
                              : d.train[size_t(order[size_t(k)].sample)].V);
      }
      for (int64_t k = first + mine.lo; k < first + mine.hi; ++k) {
        const size_t s = size_t(order[size_t(k)].sample);
        items.push_back({&V[size_t(k - first - mine.lo)], &d.train[s].F, &d.train_topology[s]});
      }
      const LossTargets t = make_targets(items, c.normals);
      Rng uv = Rng(uint64_t(c.seed), 4).split(uint64_t(global_step));
      const std::string where = "epoch " + std::to_string(epoch + 1) + ", batch " + std::to_string(position + 1);
      if (c.inject_nan_step == global_step + 1) inject_nan_next_step(c.inject_nan);  // testing
      last = train_step(model, opt, t, uv, StepLoss{c.weights, c.reduction, c.l1_reduction, where, shard});
      ++steps_here;
      const bool stop = any_rank_stops(g_interrupted || (c.stop_after_steps > 0 && steps_here >= c.stop_after_steps));
      const float total = last.total.item();
      train_sums.add(last, total, end - first);
      if (writer)
        bar.update(position + 1, loss_text(train_sums, last) + "  " +
                                     std::to_string(int(double(end) / bar.elapsed())) + " shapes/s",
                   std::max<int64_t>(1, batches / 4));
      if (stop) {
        save(run / "last.safetensors", epoch, position + 1, global_step + 1);
        if (writer)
          std::fprintf(stderr, "\ninterrupted: saved %s; continue with: qloss train --resume %s\n",
                       (run / "last.safetensors").c_str(), c.out.c_str());
        return 130;
      }
    }
    if (!writer) {  // the other ranks go on to the next epoch and wait there for rank 0
      position = 0;
      train_sums = LossSums();
      continue;
    }
    const LocalPass alone;  // rank 0 alone, on whole batches
    if (c.bn_stats == "recompute") recompute_bn(model, d, c);
    const LossSums test = evaluate(model, d, c);
    const size_t terms = train_sums.sum.size() - 1;
    char lr[32];
    std::snprintf(lr, sizeof lr, "%.9g", opt.options.lr);
    metrics += std::to_string(epoch + 1) + "," + lr + csv_values(train_sums, terms) +
               (test.count > 0 ? csv_values(test, terms) : std::string(terms + 1, ',')) + "\n";
    write_file_atomically((run / "metrics.csv").string(), metrics);
    char row[96];
    std::snprintf(row, sizeof row, "%lld,%.3f,%.2f\n", (long long)epoch + 1, bar.elapsed(),
                  train_sums.count / bar.elapsed());
    write_file_atomically((run / "timing.csv").string(), timing += row);
    bar.finish("train " + loss_text(train_sums, last) + (test.count > 0 ? " | test " + loss_text(test, last) : ""));
    const double score = test.count > 0 ? test.mean(0) : train_sums.mean(0);
    const bool improved = score < best;
    if (improved) best = score;
    position = 0;
    train_sums = LossSums();
    if (improved) save(run / "best.safetensors", epoch + 1, 0, global_step);  // before last: see trainer.h
    save(run / "last.safetensors", epoch + 1, 0, global_step);
    if (c.on_epoch) c.on_epoch(epoch + 1, bar.elapsed());
  }
  if (writer) std::fprintf(stderr, "done: %s (metrics.csv, last.safetensors, best.safetensors)\n", c.out.c_str());
  return 0;
}

}  // namespace qloss
