// train_data.h: the data a run trains on, and the passes over it that are not training steps —
// the test loss of an epoch, BatchNorm's recomputed statistics (--bn-stats recompute) and the loss
// terms of the initialised model (how qloss experiment weights a two-term loss).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "losses/targets.h"
#include "tools/train/augment.h"
#include "tools/train/run_records.h"
#include "tools/train/sample.h"
#include "tools/train/train_config.h"

namespace qloss {

struct TrainData {
  std::vector<Sample> train, test;
  std::vector<MeshTopology> train_topology, test_topology;
};

// Every folder of data_folders(c): their train splits, then their test splits, each sample with
// the first one's vertex count. A dataset that does not fit the flags (no samples, too few, fewer
// vertices than k) is a usage error (exit 2); a damaged sample file is a failure (exit 1).
TrainData load_train_data(const TrainConfig& c);

// The shapes order[lo, hi) of an epoch's order as a batch, each augmented (with c.augment) by
// Rng(seed, 3).split(epoch << 32 | its position in the epoch).
LossTargets train_batch(const TrainData& d, const TrainConfig& c, const std::vector<Variant>& order, int64_t epoch,
                        int64_t lo, int64_t hi);

// The model as run_training starts it: parameters drawn from Rng(seed, 1) by c.init's scheme.
void init_model(AutoEncoder& model, const TrainConfig& c);

// The mean loss terms over the test split, in eval mode, without gradients.
LossSums test_loss(AutoEncoder& model, const TrainData& d, const TrainConfig& c);

// --bn-stats recompute: BatchNorm's running statistics for the current weights (tools/train/update_bn.h),
// from up to 64 train shapes spread evenly over the split, as is (no augmentation), with eval's
// inputs: the decoder's regular uv grid and the encoder's fixed point subset.
void recompute_bn(AutoEncoder& model, const TrainData& d, const TrainConfig& c);

// The mean of each loss term over the train split with the model as initialised (seed, init scheme),
// before any update: batches in epoch 1's order, no augmentation, BatchNorm in training mode (batch
// statistics), no gradients. Every term of c.weights with a non-zero weight, in LossValues order,
// as (name, mean). Used to weight a two-term loss so both terms start equal (qloss experiment).
std::vector<std::pair<std::string, double>> initial_loss_terms(const TrainConfig& c);

}  // namespace qloss
