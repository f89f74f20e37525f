// bn_stats.cpp: how far a checkpoint's BatchNorm running statistics are from the statistics its
// layers actually see — the diagnostic behind the demo's test curve (tools/README.md, "BatchNorm
// running statistics"). Built by hand, not by CMake (it needs a built tree):
//   g++ -std=c++20 -O2 -march=native -fopenmp -I. -I/usr/include/eigen3 tools/scripts/bn_stats.cpp \
//       build/tools/libqloss_tools.a build/losses/libqloss_losses.a build/nn/libqloss_nn.a \
//       build/geometry/libqloss_geometry.a build/core/libqloss_core.a \
//       build/core/libqloss_core_base.a -o build/bn_stats
//
// Usage: bn_stats [--save] DATA CHECKPOINT...   (each checkpoint's folder holds its run's config.json)
// --save writes each checkpoint with its precise statistics beside it as NAME.precise.safetensors
// (model only), for qloss eval.
// One line per checkpoint: its epoch and BN step count, then the test Chamfer loss (metrics.csv's
// test_chamfer) three ways —
//   eval     the running statistics, as qloss train's test evaluation and qloss eval use them;
//   batch    BN in training mode: each layer normalises with the test batch's own statistics;
//   precise  the running statistics replaced by the exact average of the train set's batch
//            statistics (batches of the run's size, momentum 1/(i+1), training mode, no gradient,
//            the decoder on its regular uv grid as at test time);
// then the median of log10(running_var / precise_var) over the BN channels of the DGCNN, the
// latent and the decoder (> 0: the running variance is too large), the largest |log10 ratio| with
// its layer and channel, and the median of |running_mean − precise_mean| / sqrt(precise_var).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "core/autograd.h"
#include "core/error.h"
#include "nn/batchnorm.h"
#include "nn/checkpoint.h"
#include "tools/train/batch.h"
#include "tools/train/sample.h"
#include "tools/train/trained_model.h"
#include "tools/train/train_step.h"

using namespace qloss;

// The model's BatchNorm layers with their group: the DGCNN's (encoder.0), the latent's
// (encoder.2), the decoder's.
struct NamedBn {
  std::string name;
  int group;  // 0 dgcnn, 1 latent, 2 decoder
  BatchNorm* bn;
};

static std::vector<NamedBn> batch_norms(AutoEncoder& m) {
  std::vector<NamedBn> out;
  for (auto& [name, module] : m.named_modules())
    if (auto* bn = dynamic_cast<BatchNorm*>(module))
      out.push_back({name, name.rfind("encoder.0", 0) == 0 ? 0 : name.rfind("encoder", 0) == 0 ? 1 : 2, bn});
  return out;
}

struct Split {
  std::vector<Sample> shapes;
  std::vector<MeshTopology> topology;
};

static Split load(const std::string& data, const std::string& split) {
  Split s{load_split(data, split, 0), {}};
  for (const Sample& x : s.shapes) s.topology.push_back(mesh_topology(x.F, x.V.rows()));
  return s;
}

// Mean Chamfer loss over the split in batches of `batch` (the model's mode as it is).
static double split_loss(AutoEncoder& m, const Split& s, const TrainConfig& c) {
  NoGradGuard no_grad;
  double sum = 0.0;
  for (size_t i = 0; i < s.shapes.size(); i += size_t(c.batch)) {
    std::vector<MeshBatchItem> items;
    for (size_t j = i; j < std::min(s.shapes.size(), i + size_t(c.batch)); ++j)
      items.push_back({&s.shapes[j].V, &s.shapes[j].F, &s.topology[j]});
    const LossTargets t = make_targets(items);
    sum += double(checked_loss(m.forward(t.points, nullptr), t, StepLoss{c.weights, c.reduction, std::nullopt, "bn_stats", {}}).terms[0].second) *
           double(items.size());
  }
  return sum / double(s.shapes.size());
}

static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::nan("") : v[v.size() / 2];
}

int main(int argc, char** argv) {
  const bool save = argc > 1 && std::string(argv[1]) == "--save";
  const int first = save ? 2 : 1;
  if (argc < first + 2) {
    std::fprintf(stderr, "usage: bn_stats [--save] DATA CHECKPOINT...\n");
    return 2;
  }
  try {
    const Split train = load(argv[first], "train"), test = load(argv[first], "test");
    std::printf("checkpoint epoch steps | test chamfer: eval batch precise | log10 var ratio median: dgcnn "
                "latent decoder, |max| at | |mean shift|/sd median\n");
    for (int a = first + 1; a < argc; ++a) {
      TrainedModel t = load_trained(argv[a]);
      const auto meta = load_checkpoint(argv[a], *t.model, nullptr);
      AutoEncoder& m = *t.model;
      std::vector<NamedBn> bns = batch_norms(m);
      const double eval_loss = split_loss(m, test, t.config);
      // Running statistics as trained, kept to compare.
      std::vector<std::vector<float>> rm, rv;
      for (const NamedBn& b : bns) rm.push_back(b.bn->running_mean.values()), rv.push_back(b.bn->running_var.values());
      const int64_t tracked = bns.front().bn->num_batches_tracked;
      m.train();
      const double batch_loss = split_loss(m, test, t.config);
      // Precise statistics: the cumulative average over the train set's batches.
      int64_t i = 0;
      {
        NoGradGuard no_grad;
        for (size_t first = 0; first + 1 < train.shapes.size(); first += size_t(t.config.batch), ++i) {
          for (const NamedBn& b : bns) b.bn->momentum = float(1.0 / double(i + 1));
          std::vector<MeshBatchItem> items;
          for (size_t j = first; j < std::min(train.shapes.size(), first + size_t(t.config.batch)); ++j)
            items.push_back({&train.shapes[j].V, &train.shapes[j].F, &train.topology[j]});
          const LossTargets targets = make_targets(items);
          m.forward(targets.points, nullptr);
        }
      }
      m.eval();
      const double precise_loss = split_loss(m, test, t.config);
      if (save) {
        const std::string path = std::filesystem::path(argv[a]).replace_extension(".precise.safetensors").string();
        save_checkpoint(path, m, nullptr, meta);
      }
      std::vector<double> ratio[3], shift;
      double worst = 0.0;
      std::string worst_at;
      for (size_t l = 0; l < bns.size(); ++l)
        for (int64_t c = 0; c < bns[l].bn->channels; ++c) {
          const double pv = bns[l].bn->running_var.data()[c], pm = bns[l].bn->running_mean.data()[c];
          const double r = std::log10(double(rv[l][size_t(c)]) / pv);
          ratio[bns[l].group].push_back(r);
          if (std::fabs(r) > worst) worst = std::fabs(r), worst_at = bns[l].name + "[" + std::to_string(c) + "]";
          shift.push_back(std::fabs(double(rm[l][size_t(c)]) - pm) / std::sqrt(pv + 1e-30));
        }
      std::printf("%s %s %lld | %.6g %.6g %.6g | %.3f %.3f %.3f %.3f %s | %.3f\n", argv[a], meta.at("epoch").c_str(),
                  (long long)tracked, eval_loss, batch_loss, precise_loss, median(ratio[0]), median(ratio[1]),
                  median(ratio[2]), worst, worst_at.c_str(), median(shift));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bn_stats: %s\n", e.what());
    return 1;
  }
  return 0;
}
