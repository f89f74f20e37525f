// targets.h: what the losses compare a reconstruction with — one batch of input meshes.
//
// The network's input points are the mesh vertices, so every mesh quantity is indexed by the
// input point t. Shapes (B samples, N vertices each):
//   points    (B, N, 3)   vertex positions (the network input, as augmented)
//   quadrics  (B, N, 16)  Q_t, row-major 4x4 (geometry/quadrics.h), for the quadric loss
//   normals   (B, N, 3)   unit vertex normals, for the normal loss
//   meshes    B topologies (compare/mesh_topology.h), for the surface and normal losses
// A loss that is not used may leave its inputs empty (undefined tensors, no meshes).
#pragma once
#include <cstdint>
#include <vector>

#include "core/tensor.h"
#include "losses/compare/mesh_topology.h"

namespace qloss {

struct LossTargets {
  Tensor points, quadrics, normals;
  std::vector<MeshTopology> meshes;
};

// How per-point errors E (B, N) become one number.
enum class Reduction {
  PaperSum,  // sum over points, mean over the batch (the paper code's average=False)
  Mean,      // mean over points and batch (AtlasNet's convention)
};

// core's batch_mean: each shape's errors summed, the shapes added in core/tree_sum.h's tree; with
// qloss-mpi the whole batch's value on every rank (a shard's errors are its part of the batch).
Tensor reduce_points(const Tensor& errors, Reduction r);

// Throws unless t is (B, N, C) with the given B (or any B when B < 0), N and C; `what` names it.
void check_point_tensor(const Tensor& t, int64_t B, int64_t N, int64_t C, const char* what);

}  // namespace qloss
