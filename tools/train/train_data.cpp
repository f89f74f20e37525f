// train_data.cpp: loading a run's data; the test loss, the BatchNorm recompute and the loss at
// initialisation (train_data.h).
#include "tools/train/train_data.h"

#include <filesystem>

#include "core/autograd.h"
#include "core/error.h"
#include "core/parallel.h"
#include "nn/layers.h"
#include "tools/train/augment.h"
#include "tools/train/batch.h"
#include "tools/train/train_step.h"
#include "tools/train/update_bn.h"

namespace qloss {

namespace fs = std::filesystem;

// The dataset folders of a run: data, then more_data.
static std::vector<std::string> data_folders(const TrainConfig& c) {
  std::vector<std::string> all{c.data};
  all.insert(all.end(), c.more_data.begin(), c.more_data.end());
  return all;
}

TrainData load_train_data(const TrainConfig& c) {
  TrainData d;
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

LossTargets train_batch(const TrainData& d, const TrainConfig& c, const std::vector<Variant>& order, int64_t epoch,
                        int64_t lo, int64_t hi) {
  std::vector<MatrixX3d> V;
  std::vector<MeshBatchItem> items;
  for (int64_t k = lo; k < hi; ++k) {
    const Sample& s = d.train[size_t(order[size_t(k)].sample)];
    Rng aug = Rng(uint64_t(c.seed), 3).split((uint64_t(epoch) << 32) | uint64_t(k));
    V.push_back(c.augment ? augment_vertices(s.V, order[size_t(k)], aug) : s.V);
  }
  for (int64_t k = lo; k < hi; ++k) {
    const size_t s = size_t(order[size_t(k)].sample);
    items.push_back({&V[size_t(k - lo)], &d.train[s].F, &d.train_topology[s]});
  }
  return make_targets(items, c.normals);
}

void init_model(AutoEncoder& model, const TrainConfig& c) {
  Rng init_rng(uint64_t(c.seed), 1);
  init_parameters(model, c.init == "pytorch" ? InitScheme::PyTorch : InitScheme::Paper, init_rng);
}

LossSums test_loss(AutoEncoder& model, const TrainData& d, const TrainConfig& c) {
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

// In shapes / batch batches (rounded down, at least 1) of equal size but for the last. Only the
// points are needed.
void recompute_bn(AutoEncoder& model, const TrainData& d, const TrainConfig& c) {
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

std::vector<std::pair<std::string, double>> initial_loss_terms(const TrainConfig& c) {
  set_num_threads(int(c.threads));
  const TrainData d = load_train_data(c);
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

}  // namespace qloss
