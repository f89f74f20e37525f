// atlasnet.h: the AtlasNet decoder (Groueix et al., "AtlasNet: A Papier-Mâché Approach to
// Learning 3D Surface Generation", CVPR 2018) with P learned patches.
//
// Patch p maps uv ∈ [0,1]² and the latent z to a point: an MLP of 1x1 Conv1d layers on
// [uv, z] (c = latent + 2 channels): c -> c -> c/2 -> c/4 -> 3, BN + ReLU on the hidden layers,
// tanh out (the paper code's PointGenCon). M points per patch: uv uniform random while training,
// a regular grid at inference. Names: decoder.<p>.conv1..conv4, bn1..bn3.
#pragma once
#include <memory>
#include <vector>

#include "core/rng.h"
#include "nn/batchnorm.h"
#include "nn/layers.h"

namespace qloss {

class PointGenCon : public Module {
 public:
  explicit PointGenCon(int64_t c);
  // uv (1, 2, B M) and the latent z (B, c − 2) -> (1, 3, B M); column b M + m is point m of shape b.
  Tensor forward(const Tensor& uv, const Tensor& z);

  Conv1d conv1, conv2, conv3, conv4;
  BatchNorm1d bn1, bn2, bn3;
};

class AtlasNetDecoder : public Module {
 public:
  AtlasNetDecoder(int64_t latent, int64_t patches, int64_t points_per_patch);
  // z (B, latent) -> (B, patches * points_per_patch, 3). With an Rng, uv is drawn uniformly from it
  // (training); without, every patch uses the regular grid of grid_uv().
  Tensor forward(const Tensor& z, Rng* uv_rng);

  std::vector<std::unique_ptr<PointGenCon>> patches;
  int64_t latent, points_per_patch;
};

// The first layer on [uv; z] without repeating z per point: W_uv uv + W_z z_b + bias (exact up to
// rounding). uv (1, 2, B M), z (B, c − 2) -> (1, C, B M). Its composed twin conv(concat(uv, z
// repeated)) is the test oracle.
Tensor patch_input(const Tensor& uv, const Tensor& z, const Conv1d& conv);

// The regular uv grid of M points in [0,1]²: rows x cols = M with rows the largest divisor of M
// not above sqrt(M), corners included (M = 100 -> 10 x 10). Returns (2, M): u then v.
std::vector<float> grid_uv(int64_t M);
int64_t grid_rows(int64_t M);

}  // namespace qloss
