// atlasnet.cpp: the patch MLPs and the decoder.
#include "nn/atlasnet.h"

#include <cmath>

#include "core/error.h"
#include "core/ops.h"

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

Tensor PointGenCon::forward(const Tensor& y) {
  Tensor h = relu(bn1.forward(conv1.forward(y)));
  h = relu(bn2.forward(conv2.forward(h)));
  h = relu(bn3.forward(conv3.forward(h)));
  return tanh(conv4.forward(h));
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

Tensor AtlasNetDecoder::forward(const Tensor& z, Rng* uv_rng) {
  QLOSS_CHECK(z.rank() == 2 && z.size(1) == latent, "AtlasNet: latent of shape ", z.shape().str(), ", expected [B, ",
              latent, "]");
  const int64_t B = z.size(0), M = points_per_patch;
  const Tensor zexp = index_select(reshape(z, {B, latent, 1}), 2, std::vector<int64_t>(size_t(M), 0));  // (B, latent, M)
  const std::vector<float> grid = uv_rng ? std::vector<float>() : grid_uv(M);
  std::vector<Tensor> outs;
  for (auto& patch : patches) {
    std::vector<float> uv(size_t(B * 2 * M));
    for (int64_t b = 0; b < B; ++b)
      for (int64_t i = 0; i < 2 * M; ++i) uv[size_t(b * 2 * M + i)] = uv_rng ? uv_rng->uniform() : grid[size_t(i)];
    outs.push_back(patch->forward(concat({Tensor::from({B, 2, M}, std::move(uv)), zexp}, 1)));  // (B, 3, M)
  }
  return transpose(concat(outs, 2), 1, 2);  // (B, P M, 3)
}

}  // namespace qloss
