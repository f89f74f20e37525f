// autoencoder.cpp: presets and the encoder / decoder wiring.
#include "nn/autoencoder.h"

#include <utility>
#include <vector>

#include "core/error.h"
#include "core/ops.h"
#include "core/profile.h"

namespace qloss {

ModelConfig model_preset(const std::string& name) {
  ModelConfig c;
  c.preset = name;
  if (name == "paper") return c;
  if (name == "lite") {
    c.k = 10;
    c.edge_widths = {32, 32, 32, 64};
    c.embedding = 256;
    c.latent = 128;
    return c;
  }
  fail("unknown model preset '", name, "' (presets: paper, lite)");
}

Encoder::Encoder(const ModelConfig& c) : dgcnn(c.k, c.edge_widths, c.embedding), fc(c.embedding, c.latent), bn(c.latent) {
  register_module("0", dgcnn);
  register_module("1", fc);
  register_module("2", bn);
}

Tensor Encoder::forward(const Tensor& x) { return relu(bn.forward(fc.forward(dgcnn.forward(x)))); }

static const ModelConfig& checked(const ModelConfig& c) {
  QLOSS_CHECK(c.patches >= 1 && c.points % c.patches == 0, "model: ", c.points, " output points are not a multiple of ",
              c.patches, " patches");
  QLOSS_CHECK(c.k >= 1, "model: k must be >= 1");
  QLOSS_CHECK(c.encoder_points == 0 || c.encoder_points > c.k, "model: encoder_points (", c.encoder_points,
              ") must exceed k (", c.k, ")");
  return c;
}

AutoEncoder::AutoEncoder(const ModelConfig& c)
    : config(checked(c)), encoder(c), decoder(c.latent, c.patches, c.points / c.patches) {
  register_module("encoder", encoder);
  register_module("decoder", decoder);
}

// `qloss bench`'s stages (core/profile.h): "encoder convs" gets what the "knn" and "edge features"
// stages inside the encoder leave.
Tensor AutoEncoder::forward(const Tensor& x, Rng* uv_rng, const BatchShard& shard) {
  Tensor z;
  {
    StageTimer timer("encoder convs");
    z = encoder.forward(encoder_input(x, uv_rng, shard));
  }
  StageTimer timer("decoder");
  return decoder.forward(z, uv_rng, shard);
}

Tensor AutoEncoder::encode(const Tensor& x) { return encoder.forward(encoder_input(x, nullptr)); }

// Streams of encoder_input's subsets, apart from any other split of the uv generator.
static constexpr uint64_t kEncoderStreams = 0x656e636f64657200;  // "encoder\0"

Tensor AutoEncoder::encoder_input(const Tensor& x, const Rng* rng, const BatchShard& shard) const {
  QLOSS_CHECK(x.rank() == 3 && x.size(2) == 3, "model input must be (B, N, 3)");
  const int64_t B = x.size(0), N = x.size(1), M = config.encoder_points;
  if (M <= 0 || M >= N) return x;
  Tensor out = Tensor::zeros({B, M, 3});
  std::vector<int64_t> pick(static_cast<size_t>(N));
  for (int64_t b = 0; b < B; ++b) {
    if (rng) {  // the first M of a Fisher-Yates shuffle of 0..N-1
      Rng r = rng->split(kEncoderStreams + uint64_t(shard.first + b));
      for (int64_t i = 0; i < N; ++i) pick[size_t(i)] = i;
      for (int64_t i = 0; i < M; ++i) std::swap(pick[size_t(i)], pick[size_t(i + r.below(uint32_t(N - i)))]);
    } else {
      for (int64_t i = 0; i < M; ++i) pick[size_t(i)] = i * N / M;
    }
    const float* src = x.data() + b * N * 3;
    float* dst = out.data() + b * M * 3;
    for (int64_t i = 0; i < M; ++i)
      for (int d = 0; d < 3; ++d) dst[i * 3 + d] = src[pick[size_t(i)] * 3 + d];
  }
  return out;
}

}  // namespace qloss
