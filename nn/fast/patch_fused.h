// fast/patch_fused.h: the fast tier's AtlasNet patch (nn/fast/patch_fused.cpp). Plain
// counterparts: PointGenCon::forward and AtlasNetDecoder::forward (nn/atlasnet.h).
#pragma once
#include <vector>

#include "nn/atlasnet.h"
#include "nn/batchnorm.h"
#include "nn/layers.h"

namespace qloss {

// The first layer on [uv; z] without repeating z per point: W_uv uv + W_z z_b + bias (exact up to
// rounding). uv (1, 2, B M), z (B, c − 2) -> (1, C, B M).
Tensor patch_input(const Tensor& uv, const Tensor& z, const Conv1d& conv);

// The front of a patch as one op: patch_input (conv1), then bn1 → ReLU → conv2 as bn_relu_conv,
// uv (1, 2, B M), z (B, c − 2) -> (1, C2, B M). conv1's output h (1, C1, B M), the widest tensor of
// the patch, is recomputed in the backward from uv and z (a pass and a B x C1 product) rather than
// kept: 41 MB less at the paper's batch 4, the same bits as the two ops.
Tensor patch_front(const Tensor& uv, const Tensor& z, const Conv1d& conv1, BatchNorm& bn, const Conv1d& conv2);

// A patch as three fused ops: patch_front, then bn2 → ReLU → conv3 and bn3 → ReLU → conv4 as
// bn_relu_conv, then tanh. -> (1, 3, B M)
Tensor patch_fused(PointGenCon& patch, const Tensor& uv, const Tensor& z);

// Every patch of the decoder on its uv (uvs[p], (1, 2, B M)) and z (B, latent): the patches one
// per thread, forward and (as NodeGroups) backward. -> one (1, 3, B M) per patch
std::vector<Tensor> decoder_patches_fused(AtlasNetDecoder& decoder, const std::vector<Tensor>& uvs, const Tensor& z);

}  // namespace qloss
