// batch.h: a batch of meshes as the network input and the losses' targets.
#pragma once
#include <vector>

#include "geometry/normals.h"
#include "losses/targets.h"

namespace qloss {

struct MeshBatchItem {
  const MatrixX3d* V;          // #V by 3 positions (after augmentation)
  const MatrixX3i* F;          // #F by 3 faces
  const MeshTopology* topology;  // of F, computed once per sample
};

// points (B, N, 3) = the network input and targets.points; quadrics (B, N, 16) and unit vertex
// normals (B, N, 3) with the given weighting (geometry/normals.h: Area is qloss's default, Uniform
// the paper code's) computed from each item's positions. Every item has N vertices.
LossTargets make_targets(const std::vector<MeshBatchItem>& items, NormalWeighting weighting = NormalWeighting::Area);

// targets.points alone (B, N, 3): the network input, for passes that need no loss (BatchNorm's
// recomputed statistics).
Tensor make_points(const std::vector<MeshBatchItem>& items);

}  // namespace qloss
