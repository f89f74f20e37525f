// atlasnet.h: the AtlasNet decoder (Groueix et al., "AtlasNet: A Papier-Mâché Approach to
// Learning 3D Surface Generation", CVPR 2018) with P learned patches.
//
// Patch p maps uv ∈ [0,1]² and the latent z to a point: an MLP of 1x1 Conv1d layers on
// [uv, z] (c = latent + 2 channels): c -> c -> c/2 -> c/4 -> 3, BN + ReLU on the hidden layers,
// tanh out (the paper code's PointGenCon). M points per patch: uv uniform random while training,
// a regular grid at inference. Names: decoder.<p>.conv1..conv4, bn1..bn3. The fast tier runs the
// same chain as three fused ops and the patches one per thread (nn/fast/patch_fused.h).
#pragma once
#include <memory>
#include <vector>

#include "core/rng.h"
#include "core/batch_comm.h"
#include "nn/batchnorm.h"
#include "nn/layers.h"

namespace qloss {

// [uv; z] for a patch: uv (1, 2, B M) and z (B, L) -> (1, L + 2, B M), z_b repeated for each of
// its shape's M columns (column b M + m is point m of shape b).
Tensor with_latent(const Tensor& uv, const Tensor& z);

class PointGenCon : public Module {
 public:
  explicit PointGenCon(int64_t c);
  // uv (1, 2, B M) and the latent z (B, c − 2) -> (1, 3, B M); column b M + m is point m of shape b.
  Tensor forward(const Tensor& uv, const Tensor& z);

  Conv1d conv1, conv2, conv3, conv4;  // c -> c -> c/2 -> c/4 -> 3
  BatchNorm1d bn1, bn2, bn3;
};

class AtlasNetDecoder : public Module {
 public:
  AtlasNetDecoder(int64_t latent, int64_t patches, int64_t points_per_patch);
  // z (B, latent) -> (B, patches * points_per_patch, 3). With an Rng, uv is drawn uniformly from it
  // (training); without, every patch uses the regular grid of grid_uv(). With a shard, z holds
  // shapes [first, first + B) of a global batch: the Rng is drawn for all `global` shapes in order
  // and each shape keeps the uv drawn for its global index, as a forward of the whole batch would.
  Tensor forward(const Tensor& z, Rng* uv_rng, const BatchShard& shard = {});

  std::vector<std::unique_ptr<PointGenCon>> patches;
  int64_t latent, points_per_patch;
};

// The regular uv grid of M points in [0,1]²: rows x cols = M with rows the largest divisor of M
// not above sqrt(M), corners included (M = 100 -> 10 x 10). Returns (2, M): u then v.
std::vector<float> grid_uv(int64_t M);
int64_t grid_rows(int64_t M);

}  // namespace qloss
