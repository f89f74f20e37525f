// combined.h: the weighted sum of the losses (`--loss chamfer=1,quadric=1,...`: tools/train/train_config.h).
//
// Every term compares the reconstruction Y (B, M, 3) with the input mesh (LossTargets). The
// quadric, surface, normal and L1 terms use, for each input vertex t, its matched reconstructed
// point s_t = Y[x_to_y[t]], the Chamfer correspondence from input to output (as tools/scripts/baseline/
// dg_atlasnet.py). Terms with weight 0 are not computed. All use one Reduction, except that the L1
// term may have its own: the paper code's l1_loss averages over points (its default average=True,
// losses/compare/l1.h) where its other losses sum.
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "losses/targets.h"

namespace qloss {

struct LossWeights {
  double chamfer = 1.0, quadric = 0.0, surface = 0.0, normal = 0.0, l1 = 0.0;
};

struct LossValues {
  Tensor total;                                        // Σ weight · term (scalar, differentiable)
  std::vector<std::pair<std::string, float>> terms;    // each computed term's unweighted value
};

// l1_reduction: the L1 term's reduction when set, else `reduction`.
LossValues combined_loss(const Tensor& Y, const LossTargets& targets, const LossWeights& weights, Reduction reduction,
                         std::optional<Reduction> l1_reduction = std::nullopt);

}  // namespace qloss
