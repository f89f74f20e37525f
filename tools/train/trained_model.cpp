// trained_model.cpp: finding and loading a run's checkpoint; the patch-grid triangulation.
#include "tools/train/trained_model.h"

#include <filesystem>

#include "core/autograd.h"
#include "core/error.h"
#include "nn/checkpoint.h"

namespace qloss {

namespace fs = std::filesystem;

std::string checkpoint_of(const std::string& path) {
  const fs::path p = path;
  if (!fs::is_directory(p)) {
    QLOSS_CHECK(fs::exists(p), path, ": no such file or folder");
    return path;
  }
  for (const char* name : {"last.safetensors", "model.safetensors"})
    if (fs::exists(p / name)) return (p / name).string();
  throw Error(path + ": no last.safetensors or model.safetensors (is it a run folder of qloss train, or a model "
              "folder of qloss export?)");
}

TrainedModel load_trained(const std::string& path) {
  TrainedModel t;
  const fs::path file = checkpoint_of(path);
  const fs::path run = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const fs::path cfg = run / "config.json";
  QLOSS_CHECK(fs::exists(cfg), cfg.string(), ": no such file (the checkpoint's run folder must hold its config.json)");
  t.config = load_config(cfg.string());
  t.model = std::make_unique<AutoEncoder>(t.config.model);
  t.metadata = load_checkpoint(file.string(), *t.model, nullptr);
  t.model->eval();
  t.checkpoint = file.string();
  return t;
}

std::vector<float> encode_shape(AutoEncoder& model, const MatrixX3d& V) {
  NoGradGuard no_grad;
  const int64_t N = V.rows();
  std::vector<float> x(size_t(N * 3));
  for (int64_t i = 0; i < N * 3; ++i) x[size_t(i)] = float(V.data()[i]);
  const Tensor z = model.encode(Tensor::from({1, N, 3}, std::move(x)));  // (1, L)
  return std::vector<float>(z.data(), z.data() + z.numel());
}

Reconstruction reconstruct(AutoEncoder& model, const MatrixX3d& V) { return decode_latent(model, encode_shape(model, V)); }

Reconstruction decode_latent(AutoEncoder& model, const std::vector<float>& z) {
  NoGradGuard no_grad;
  const int64_t L = model.config.latent;
  QLOSS_CHECK(int64_t(z.size()) == L, "decode_latent: expected a latent of ", L, " values, got ", z.size());
  const Tensor y = model.decoder.forward(Tensor::from({1, L}, z), nullptr);  // (1, M, 3)
  const int64_t M = y.size(1), P = model.config.patches, per = M / P;
  const int64_t rows = grid_rows(per), cols = per / rows;
  Reconstruction r;
  r.points.resize(M, 3);
  for (int64_t i = 0; i < M * 3; ++i) r.points.data()[i] = y.data()[i];
  r.patch_V = r.points;
  r.patch.resize(M);
  r.patch_F.resize(P * (rows - 1) * (cols - 1) * 2, 3);
  int64_t f = 0;
  for (int64_t p = 0; p < P; ++p) {
    for (int64_t i = 0; i < per; ++i) r.patch(p * per + i) = int(p);
    for (int64_t a = 0; a + 1 < rows; ++a)
      for (int64_t b = 0; b + 1 < cols; ++b) {
        const int v00 = int(p * per + a * cols + b), v01 = v00 + 1, v10 = v00 + int(cols), v11 = v10 + 1;
        r.patch_F.row(f++) << v00, v01, v11;
        r.patch_F.row(f++) << v00, v11, v10;
      }
  }
  return r;
}

}  // namespace qloss
