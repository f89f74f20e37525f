// test_train.cpp: `qloss train` on a tiny configuration — bitwise identical at 1 and 2 threads,
// bitwise identical after an interruption and --resume, and a recorded short run reproduced.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/sample.h"
#include "tools/trainer.h"
#include "tests/test_util.h"

namespace qloss::test {

namespace fs = std::filesystem;

// An octahedron split once (every triangle into 4, midpoints pushed onto the unit sphere):
// 18 vertices, 32 faces, closed.
static void small_sphere(MatrixX3d& V, MatrixX3i& F) {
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
// cases in parallel).
static std::string tiny_dataset(const std::string& tag) {
  const std::string dir = temp_dir("train_data_" + tag);
  fs::create_directories(dir + "/samples");
  std::ofstream train(dir + "/train.txt"), test(dir + "/test.txt");
  for (int i = 0; i < 6; ++i) {
    Sample s;
    s.name = "shape" + std::to_string(i);
    small_sphere(s.V, s.F);
    s.V.col(0) *= 1.0 + 0.15 * i;
    s.V.col(2) *= 1.0 - 0.1 * i;
    s.V /= s.V.rowwise().norm().maxCoeff();
    save_sample(sample_path(dir, s.name), s);
    (i < 4 ? train : test) << s.name << "\n";
  }
  return dir;
}

static TrainConfig tiny_config(const std::string& data, const std::string& out, int threads) {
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

static std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, path, " is missing");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

static std::string run(const TrainConfig& c) {
  fs::remove_all(c.out);
  fs::create_directories(c.out);
  REQUIRE(run_training(c, false) == 0);
  return c.out;
}

TEST_CASE("train: 1 and 2 threads give identical metrics and checkpoint bytes") {
  const std::string data = tiny_dataset("threads"), base = temp_dir("train_threads");
  const std::string one = run(tiny_config(data, base + "/one", 1)), two = run(tiny_config(data, base + "/two", 2));
  CHECK(read(one + "/metrics.csv") == read(two + "/metrics.csv"));
  CHECK(read(one + "/last.safetensors") == read(two + "/last.safetensors"));
  CHECK(read(one + "/best.safetensors") == read(two + "/best.safetensors"));
  const std::string again = run(tiny_config(data, base + "/again", 2));
  CHECK(read(one + "/metrics.csv") == read(again + "/metrics.csv"));
}

TEST_CASE("train: an interrupted run resumed ends bit-identical to an uninterrupted one") {
  const std::string data = tiny_dataset("resume"), base = temp_dir("train_resume");
  const std::string whole = run(tiny_config(data, base + "/whole", 2));
  TrainConfig c = tiny_config(data, base + "/cut", 2);
  fs::create_directories(c.out);
  c.stop_after_steps = 3;  // mid-epoch: 4 shapes x 4 variants = 16 per epoch, batches of 3
  REQUIRE(run_training(c, false) == 130);
  c.stop_after_steps = 4;
  REQUIRE(run_training(c, true) == 130);  // stopped again, in the next epoch
  c.stop_after_steps = 0;
  REQUIRE(run_training(c, true) == 0);
  CHECK(read(whole + "/metrics.csv") == read(c.out + "/metrics.csv"));
  CHECK(read(whole + "/last.safetensors") == read(c.out + "/last.safetensors"));
}

// The recorded run: tests/fixtures/train_regression.csv holds the metrics.csv of this configuration
// (written by this test when QLOSS_RECORD_REGRESSION=1). Every value must agree within 1e-4 relative:
// another compiler or flags may round differently, nothing more.
TEST_CASE("train: a short recorded run is reproduced") {
  const std::string data = tiny_dataset("regression"), out = run(tiny_config(data, temp_dir("train_regression") + "/r", 1));
  const std::string got = read(out + "/metrics.csv"), fixture = fixture_path("train_regression.csv");
  if (std::getenv("QLOSS_RECORD_REGRESSION")) std::ofstream(fixture) << got;
  std::istringstream a(got), b(read(fixture));
  std::string la, lb;
  int rows = 0;
  while (std::getline(b, lb)) {
    REQUIRE(std::getline(a, la));
    if (rows++ == 0) {
      CHECK(la == lb);  // the header
      continue;
    }
    std::istringstream ca(la), cb(lb);
    std::string xa, xb;
    while (std::getline(cb, xb, ',')) {
      REQUIRE(std::getline(ca, xa, ','));
      const double va = std::stod(xa), vb = std::stod(xb);
      CHECK_MESSAGE(std::abs(va - vb) <= 1e-4 * std::abs(vb), "row ", rows, ": ", xa, " vs recorded ", xb);
    }
  }
  CHECK(rows == 4);  // header + 3 epochs
}

}  // namespace qloss::test
