// trained_model.h: a trained model loaded back from a run folder or a checkpoint, and what it
// makes of a shape (the reconstruction as points and as AtlasNet patch meshes).
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nn/autoencoder.h"
#include "tools/train/sample.h"
#include "tools/train/trainer.h"

namespace qloss {

struct TrainedModel {
  TrainConfig config;
  std::unique_ptr<AutoEncoder> model;  // in eval mode
  std::string checkpoint;
  std::map<std::string, std::string> metadata;  // the checkpoint's (epoch, global_step, ...)
};

// The checkpoint a path names: a file as is; a run folder's last.safetensors (the final model); a
// model folder's model.safetensors (qloss export: weights only, e.g. data/models/lite). An Error
// when there is none.
std::string checkpoint_of(const std::string& run_or_checkpoint);

// RUN_DIR, a model folder or a checkpoint file (checkpoint_of), its folder's config.json giving
// the model.
TrainedModel load_trained(const std::string& run_or_checkpoint);

struct Reconstruction {
  MatrixX3d points;       // M by 3: every patch's regular uv grid mapped by the decoder
  MatrixX3d patch_V;      // the same points ...
  MatrixX3i patch_F;      // ... triangulated per patch along its uv grid (2 triangles per grid cell)
  Eigen::VectorXi patch;  // M: the patch of each point
};

// The model's reconstruction of V (#V by 3, normalised), on the regular grid, no graph:
// decode_latent(model, encode_shape(model, V)).
Reconstruction reconstruct(AutoEncoder& model, const MatrixX3d& V);
// The latent of V (#V by 3, normalised): model.config.latent floats, no graph (AutoEncoder::encode).
std::vector<float> encode_shape(AutoEncoder& model, const MatrixX3d& V);
// The decoder's points for the latent z (model.config.latent floats), on the regular grid.
Reconstruction decode_latent(AutoEncoder& model, const std::vector<float>& z);

}  // namespace qloss
