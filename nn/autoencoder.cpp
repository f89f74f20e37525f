// autoencoder.cpp: presets and the encoder / decoder wiring.
#include "nn/autoencoder.h"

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
  return c;
}

AutoEncoder::AutoEncoder(const ModelConfig& c)
    : config(checked(c)), encoder(c), decoder(c.latent, c.patches, c.points / c.patches) {
  register_module("encoder", encoder);
  register_module("decoder", decoder);
}

// The stage timers of `qloss bench` (core/profile.h) wrap the two halves here; stages are flat, so
// "encoder convs" gets what the DGCNN's own "knn" and "edge features" stages leave (the head,
// Linear, BN, ReLU).
Tensor AutoEncoder::forward(const Tensor& x, Rng* uv_rng) {
  Tensor z;
  {
    StageTimer timer("encoder convs");
    z = encode(x);
  }
  StageTimer timer("decoder");
  return decoder.forward(z, uv_rng);
}

Tensor AutoEncoder::encode(const Tensor& x) { return encoder.forward(x); }

}  // namespace qloss
