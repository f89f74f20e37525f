// atlasnet.cpp: an AtlasNet patch as the paper code's PointGenCon writes it — conv, BN, ReLU on
// [uv; z] — and the decoder, one patch after the other. In the fast tier the patch runs as fused
// ops and the patches one per thread (nn/fast/patch_fused.h).
#include "nn/atlasnet.h"

#include <cmath>

#include "core/error.h"
#include "core/kernels.h"
#include "core/ops.h"
#include "nn/fast/patch_fused.h"

namespace qloss {

PointGenCon::PointGenCon(int64_t c)
    : conv1(c, c), conv2(c, c / 2), conv3(c / 2, c / 4), conv4(c / 4, 3), bn1(c), bn2(c / 2), bn3(c / 4) {
  register_module("conv1", conv1);
  register_module("conv2", conv2);
  register_module("conv3", conv3);
  register_module("conv4", conv4);
  register_module("bn1", bn1);
  register_module("bn2", bn2);
  register_module("bn3", bn3);
}

Tensor with_latent(const Tensor& uv, const Tensor& z) {
  const int64_t B = z.size(0), L = z.size(1), P = uv.size(2), M = P / B;
  QLOSS_CHECK(uv.rank() == 3 && uv.size(0) == 1 && uv.size(1) == 2 && P % B == 0, "AtlasNet: uv ", uv.shape().str(),
              " does not fit a latent ", z.shape().str());
  std::vector<int64_t> shape_of(static_cast<size_t>(P));  // column -> its shape
  for (int64_t c = 0; c < P; ++c) shape_of[size_t(c)] = c / M;
  const Tensor zs = index_select(reshape(transpose(z, 0, 1), {1, L, B}), 2, shape_of);  // (1, L, B M)
  return concat({uv, zs}, 1);                                                           // (1, L + 2, B M)
}

// The MLP on [uv; z].
Tensor PointGenCon::forward(const Tensor& uv, const Tensor& z) {
  if (!plain_kernels()) return patch_fused(*this, uv, z);
  Tensor h = with_latent(uv, z);
  h = relu(bn1.forward(conv1.forward(h)));
  h = relu(bn2.forward(conv2.forward(h)));
  h = relu(bn3.forward(conv3.forward(h)));
  return tanh(conv4.forward(h));  // (1, 3, B M)
}

AtlasNetDecoder::AtlasNetDecoder(int64_t latent_, int64_t count, int64_t m) : latent(latent_), points_per_patch(m) {
  QLOSS_CHECK(count >= 1 && m >= 1, "AtlasNet: need at least one patch and one point per patch");
  for (int64_t p = 0; p < count; ++p) {
    patches.push_back(std::make_unique<PointGenCon>(latent + 2));
    register_module(std::to_string(p), *patches.back());
  }
}

int64_t grid_rows(int64_t M) {
  int64_t rows = int64_t(std::sqrt(double(M)));
  while (M % rows) --rows;
  return rows;
}

std::vector<float> grid_uv(int64_t M) {
  const int64_t rows = grid_rows(M), cols = M / rows;
  std::vector<float> uv(size_t(2 * M));
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < cols; ++c) {
      uv[size_t(r * cols + c)] = cols > 1 ? float(c) / float(cols - 1) : 0.5f;
      uv[size_t(M + r * cols + c)] = rows > 1 ? float(r) / float(rows - 1) : 0.5f;
    }
  return uv;
}

Tensor AtlasNetDecoder::forward(const Tensor& z, Rng* uv_rng, const BatchShard& shard) {
  QLOSS_CHECK(z.rank() == 2 && z.size(1) == latent, "AtlasNet: latent of shape ", z.shape().str(), ", expected [B, ",
              latent, "]");
  const int64_t B = z.size(0), M = points_per_patch, P = B * M, count = int64_t(patches.size());
  const int64_t first = shard.global > 0 ? shard.first : 0, global = shard.global > 0 ? shard.global : B;
  QLOSS_CHECK(first >= 0 && first + B <= global, "AtlasNet: shapes [", first, ", ", first + B, ") of a batch of ",
              global);
  const std::vector<float> grid = uv_rng ? std::vector<float>() : grid_uv(M);
  // Each patch its own uv, drawn here in patch order; then the patches.
  std::vector<Tensor> uvs;
  for (int64_t p = 0; p < count; ++p) {
    // uv (1, 2, B M): column b M + m; drawn per shape of the global batch in the order
    // u_0..u_{M-1}, v_0..v_{M-1}; shape b of the shard is shape first + b of the batch.
    std::vector<float> uv(size_t(2 * P));
    for (int64_t g = 0; g < global; ++g) {
      const int64_t b = g - first;
      for (int64_t i = 0; i < 2 * M; ++i) {
        const float value = uv_rng ? uv_rng->uniform() : grid[size_t(i)];
        if (b >= 0 && b < B) uv[size_t((i / M) * P + b * M + i % M)] = value;
      }
    }
    uvs.push_back(Tensor::from({1, 2, P}, std::move(uv)));
  }
  std::vector<Tensor> outs;
  if (!plain_kernels()) {
    outs = decoder_patches_fused(*this, uvs, z);
  } else {
    for (int64_t p = 0; p < count; ++p) outs.push_back(patches[size_t(p)]->forward(uvs[size_t(p)], z));  // (1, 3, B M)
  }
  // (1, 3, patches B M), columns (patch, b, m) -> (B, patches M, 3)
  const Tensor y = permute(reshape(concat(outs, 2), {3, count, B, M}), {2, 1, 3, 0});
  return reshape(y, {B, count * M, 3});
}

}  // namespace qloss
