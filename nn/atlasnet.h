// atlasnet.h: the AtlasNet decoder (Groueix et al., "AtlasNet: A Papier-Mâché Approach to
// Learning 3D Surface Generation", CVPR 2018) with P learned patches.
//
// Patch p maps uv ∈ [0,1]² and the latent z to a point: an MLP of 1x1 Conv1d layers on
// [uv, z] (c = latent + 2 channels): c -> c -> c/2 -> c/4 -> 3, BN + ReLU on the hidden layers,
// tanh out (the paper code's PointGenCon). M points per patch: uv uniform random while training,
// a regular grid at inference. Names: decoder.<p>.conv1..conv4, bn1..bn3.
// PyTorch's patch reads relu(bn1(conv1(x))), relu(bn2(conv2(x))), relu(bn3(conv3(x))), tanh(conv4(x));
// ours runs the same chain as three blocks, each one fused op: conv1 on [uv, z] with bn1 → ReLU →
// conv2 (patch_front), then two hidden layers that each fuse bn_i → ReLU with the conv that reads
// them (bn_relu_conv).
#pragma once
#include <memory>
#include <vector>

#include "core/rng.h"
#include "core/batch_comm.h"
#include "nn/batchnorm.h"
#include "nn/bn_relu_conv.h"
#include "nn/layers.h"

namespace qloss {

// The first layer on [uv; z] without repeating z per point: W_uv uv + W_z z_b + bias (exact up to
// rounding). uv (1, 2, B M), z (B, c − 2) -> (1, C, B M). atlasnet.cpp holds patch_input_forward,
// patch_input_backward and the reference side by side.
Tensor patch_input(const Tensor& uv, const Tensor& z, const Conv1d& conv);
// The same from core ops, conv(concat(uv, z repeated for each of a shape's M columns)): the oracle.
Tensor patch_input_reference(const Tensor& uv, const Tensor& z, const Conv1d& conv);

// The front of a patch as one op: patch_input (conv1), then bn1 → ReLU → conv2 as bn_relu_conv,
// uv (1, 2, B M), z (B, c − 2) -> (1, C2, B M). conv1's output h (1, C1, B M), the widest tensor of
// the patch, is recomputed in the backward from uv and z (a pass and a B x C1 product) rather than
// kept: 41 MB less at the paper's batch 4, the same bits as the two ops.
Tensor patch_front(const Tensor& uv, const Tensor& z, const Conv1d& conv1, BatchNorm& bn, const Conv1d& conv2);
// The same as the two ops, bn_relu_conv(patch_input(uv, z, conv1), bn, conv2, B): the oracle.
Tensor patch_front_reference(const Tensor& uv, const Tensor& z, const Conv1d& conv1, BatchNorm& bn,
                             const Conv1d& conv2);

// The blocks of a patch, each owning its layers and computing with one fused op. Not Modules of
// their own: the patch registers their conv and BN under the paper's names.
struct PatchFront {  // conv1 on [uv; z] → bn1 → ReLU → conv2
  PatchFront(int64_t in, int64_t mid, int64_t out) : conv1(in, mid), bn(mid), conv2(mid, out) {}
  Tensor forward(const Tensor& uv, const Tensor& z) { return patch_front(uv, z, conv1, bn, conv2); }

  Conv1d conv1;
  BatchNorm1d bn;  // bn1
  Conv1d conv2;
};

struct BnReluConv {  // bn_i → ReLU → conv_{i+1}: x (1, in, B M) -> (1, out, B M)
  BnReluConv(int64_t in, int64_t out) : bn(in), conv(in, out) {}
  // shapes: the B shapes whose points are x's columns (B runs of M), for the per-shape sums.
  Tensor forward(const Tensor& x, int64_t shapes) { return bn_relu_conv(x, bn, conv, shapes); }

  BatchNorm1d bn;
  Conv1d conv;
};

class PointGenCon : public Module {
 public:
  explicit PointGenCon(int64_t c);
  // uv (1, 2, B M) and the latent z (B, c − 2) -> (1, 3, B M); column b M + m is point m of shape b.
  Tensor forward(const Tensor& uv, const Tensor& z);

  PatchFront front;                // conv1, bn1, conv2
  BnReluConv hidden2, hidden3;     // (bn2, conv3), (bn3, conv4)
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
