// autoencoder.h: DG-AtlasNet, the paper's auto-encoder, and its presets.
//
//   encoder.0  DGCNNEncoder (k-NN EdgeConv x 4, conv to `embedding`, max over points)
//   encoder.1  Linear(embedding -> latent),  encoder.2  BatchNorm1d(latent),  then ReLU
//   decoder.p  AtlasNet patch p = 0 .. patches − 1
// x (B, N, 3) -> z (B, latent) -> reconstruction (B, patches * points/patches, 3).
// State names equal the PyTorch model's (tools/scripts/baseline/dg_atlasnet.py) for the paper preset,
// so checkpoints move between the two.
#pragma once
#include <array>
#include <string>

#include "nn/atlasnet.h"
#include "nn/dgcnn.h"

namespace qloss {

struct ModelConfig {
  std::string preset = "paper";
  int64_t k = 20;
  std::array<int64_t, 4> edge_widths{64, 64, 64, 128};
  int64_t embedding = 1024, latent = 1024, patches = 25, points = 2500;
  // The encoder sees this many of each shape's N input points (0: all of them): in training a
  // fresh random subset per shape and step, in eval a fixed, evenly strided one (encoder_input).
  // The losses still compare the reconstruction with all N points. Not the paper's (it feeds all
  // 2500); the kNN graph costs N^2, so fewer points train faster.
  int64_t encoder_points = 0;
};

// "paper": the paper's model, 44,327,618 parameters (k 20, widths 64-64-64-128, embedding 1024,
// latent 1024, 25 patches, 2500 points). "lite": k 10, widths 32-32-32-64, embedding 256,
// latent 128, 25 patches of 100 points — 788,578 parameters, trains the bundled data in minutes.
ModelConfig model_preset(const std::string& name);

class Encoder : public Module {
 public:
  explicit Encoder(const ModelConfig& c);
  Tensor forward(const Tensor& x);  // (B, N, 3) -> (B, latent)

  DGCNNEncoder dgcnn;
  Linear fc;
  BatchNorm1d bn;
};

class AutoEncoder : public Module {
 public:
  explicit AutoEncoder(const ModelConfig& c);
  // uv_rng: random uv (training) when given, the regular grid otherwise. shard: x is that part of
  // a global batch (core/batch_comm.h); every random draw is the one of its shape in the whole batch.
  Tensor forward(const Tensor& x, Rng* uv_rng, const BatchShard& shard = {});
  // The latent alone, (B, N, 3) -> (B, latent): the encoder's output after Linear, BN and ReLU,
  // exactly what forward hands the decoder (in eval mode: the embedding of each shape).
  Tensor encode(const Tensor& x);
  // What the encoder sees of x (B, N, 3): x itself when config.encoder_points is 0 or >= N, else
  // (B, M, 3) with M = encoder_points: with rng, each shape's M points drawn without replacement
  // from a split of rng per shape (rng itself does not advance) — the split of shape shard.first + b
  // for shape b; without, points floor(i N / M), i < M.
  Tensor encoder_input(const Tensor& x, const Rng* rng, const BatchShard& shard = {}) const;

  ModelConfig config;
  Encoder encoder;
  AtlasNetDecoder decoder;
};

}  // namespace qloss
