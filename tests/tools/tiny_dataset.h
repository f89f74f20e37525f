// tiny_dataset.h: the smallest training setup of the tools tests — six stretched 18-vertex spheres
// and a model of a few thousand parameters, trained in well under a second.
#pragma once
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "tests/test_util.h"
#include "tools/train/sample.h"
#include "tools/train/trainer.h"

namespace qloss::test {

// An octahedron split once (every triangle into 4, midpoints pushed onto the unit sphere):
// 18 vertices, 32 faces, closed.
inline void small_sphere(MatrixX3d& V, MatrixX3i& F) {
  std::vector<Eigen::RowVector3d> v = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int base[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  std::map<std::pair<int, int>, int> mid;
  auto midpoint = [&](int a, int b) {
    auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    v.push_back((v[size_t(a)] + v[size_t(b)]).normalized());
    return mid[key] = int(v.size()) - 1;
  };
  std::vector<std::array<int, 3>> f;
  for (auto& t : base) {
    const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
    f.push_back({t[0], ab, ca});
    f.push_back({t[1], bc, ab});
    f.push_back({t[2], ca, bc});
    f.push_back({ab, bc, ca});
  }
  V.resize(Eigen::Index(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) V.row(Eigen::Index(i)) = v[i];
  F.resize(Eigen::Index(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) F.row(Eigen::Index(i)) << f[i][0], f[i][1], f[i][2];
}

// Six stretched spheres: 4 to train on, 2 to test (in a folder of the test's own: ctest runs the
// cases in parallel). With `train_shapes` other than 4, that many to train on and 2 to test, stretched
// also along y past the sixth.
inline std::string tiny_dataset(const std::string& tag, int train_shapes = 4) {
  const std::string dir = temp_dir("train_data_" + tag);
  std::filesystem::create_directories(dir + "/samples");
  std::ofstream train(dir + "/train.txt"), test(dir + "/test.txt");
  for (int i = 0; i < train_shapes + 2; ++i) {
    Sample s;
    s.name = "shape" + std::to_string(i);
    small_sphere(s.V, s.F);
    s.V.col(0) *= 1.0 + 0.15 * (i % 6);
    s.V.col(1) *= 1.0 + 0.08 * (i / 6);
    s.V.col(2) *= 1.0 - 0.1 * (i % 6);
    s.V /= s.V.rowwise().norm().maxCoeff();
    save_sample(sample_path(dir, s.name), s);
    (i < train_shapes ? train : test) << s.name << "\n";
  }
  return dir;
}

inline TrainConfig tiny_config(const std::string& data, const std::string& out, int threads) {
  TrainConfig c;
  c.data = data;
  c.out = out;
  c.model.preset = "tiny";
  c.model.k = 4;
  c.model.edge_widths = {8, 8, 8, 16};
  c.model.embedding = 32;
  c.model.latent = 16;
  c.model.patches = 4;
  c.model.points = 24;
  c.weights = parse_loss_weights("chamfer=1,quadric=1,surface=0.5,normal=0.01,l1=0.1");
  c.epochs = 3;
  c.batch = 3;
  c.lr = 1e-3;
  c.lr_step = 2;
  c.augment = true;
  c.seed = 7;
  c.threads = threads;
  return c;
}

// run_training(c) in a fresh c.out (emptied first); returns c.out.
inline std::string train_fresh(const TrainConfig& c) {
  std::filesystem::remove_all(c.out);
  std::filesystem::create_directories(c.out);
  REQUIRE(run_training(c, false) == 0);
  return c.out;
}

}  // namespace qloss::test
