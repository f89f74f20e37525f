// test_model.cpp: DG-AtlasNet — names and sizes equal the PyTorch model's, kNN, the uv grid, and
// forward output and every parameter gradient against PyTorch (fixture model.safetensors).
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>

#include "core/ops.h"
#include "core/rng.h"
#include "core/autograd.h"
#include "nn/autoencoder.h"
#include "nn/layers.h"
#include "nn/knn.h"
#include "nn/fast/knn_fast.h"
#include "tests/fixture.h"

namespace qloss::test {

TEST_CASE("model: the paper preset has the PyTorch model's parameter count and state names") {
  AutoEncoder m(model_preset("paper"));
  CHECK(m.parameter_count() == 44327618);  // sum(p.numel() for p in DGAtlasNet().parameters())
  const std::vector<StateEntry> state = m.state_dict();
  CHECK(state.size() == 612);  // len(DGAtlasNet().state_dict())
  CHECK(state[0].name == "encoder.0.conv1.weight");
  CHECK(state[5].name == "encoder.0.bn1.weight");
  CHECK(state[9].name == "encoder.0.bn1.num_batches_tracked");
  CHECK(state.back().name == "decoder.24.bn3.num_batches_tracked");
  CHECK(AutoEncoder(model_preset("lite")).parameter_count() == 788578);
  CHECK_THROWS_WITH(model_preset("huge"), doctest::Contains("unknown model preset 'huge'"));
}

TEST_CASE("model: knn lists the k closest points, itself first, ties to the lowest index") {
  // Points on a line at 0, 1, 2, 3, 5: neighbours of 2 are 2, then 1 and 3 (tie -> 1), then 0.
  Tensor f = Tensor::from({1, 5, 1}, {0, 1, 2, 3, 5});
  Indices idx = knn(f, 4);
  CHECK(std::vector<int64_t>(idx.data.begin() + 8, idx.data.begin() + 12) == std::vector<int64_t>{2, 1, 3, 0});
  CHECK(std::vector<int64_t>(idx.data.begin() + 16, idx.data.begin() + 20) == std::vector<int64_t>{4, 3, 2, 1});
  CHECK_THROWS_WITH(knn(f, 6), doctest::Contains("k = 6 must be in [1, 5]"));
}

// Brute force: squared distances of integer features are exact in any summation order, so they
// equal knn's own; sorted by (distance, index), first k.
static std::vector<int64_t> knn_reference(const std::vector<float>& f, int64_t B, int64_t N, int64_t D, int64_t k) {
  std::vector<int64_t> out;
  for (int64_t b = 0; b < B; ++b)
    for (int64_t i = 0; i < N; ++i) {
      std::vector<std::pair<double, int64_t>> row;
      for (int64_t j = 0; j < N; ++j) {
        double d = 0.0;
        for (int64_t c = 0; c < D; ++c) {
          const double e = double(f[size_t((b * N + i) * D + c)]) - double(f[size_t((b * N + j) * D + c)]);
          d += e * e;
        }
        row.emplace_back(d, j);
      }
      std::sort(row.begin(), row.end());
      for (int64_t j = 0; j < k; ++j) out.push_back(row[size_t(j)].second);
    }
  return out;
}

TEST_CASE("model: knn (fast and plain) equals brute force, ties included, for any N, k and width") {
  // Small integer coordinates: many exact ties, which must go to the lowest index. N = 300 has
  // fewer blocks than k and takes the one-pass path; the others the bounded selection, with a
  // part-filled last group (700, 2500) or none (1024).
  Rng rng(7, 0);
  for (auto [N, D, k, range] : std::vector<std::array<int64_t, 4>>{
           {300, 3, 20, 4}, {700, 3, 20, 4}, {1024, 8, 20, 2}, {2500, 3, 20, 6}, {700, 64, 20, 1},
           {700, 3, 1, 4}, {513, 2, 513, 3}, {2500, 16, 40, 1}}) {
    CAPTURE(N);
    CAPTURE(D);
    CAPTURE(k);
    const int64_t B = 2;
    std::vector<float> f(size_t(B * N * D));
    for (float& v : f) v = float(int64_t(rng.below(uint32_t(2 * range + 1))) - range);
    const Tensor t = Tensor::from({B, N, D}, f);
    CHECK(knn_fast(t, k).data == knn_reference(f, B, N, D, k));
    CHECK(knn_plain(t, k).data == knn_reference(f, B, N, D, k));
  }
}

TEST_CASE("model: knn's bounded selection equals the one-pass insertion and the plain k-NN on real-valued features") {
  // Rounded distances, including slightly negative self-distances and −0: both selections see
  // the same floats and must pick the same indices in the same order.
  Rng rng(11, 0);
  for (auto [N, D, scale] : std::vector<std::array<double, 3>>{{2500, 3, 1.0}, {1500, 64, 0.1}, {777, 5, 1e3}}) {
    CAPTURE(N);
    std::vector<float> f(size_t(2 * N * D));
    for (float& v : f) v = float(scale * rng.normal());
    for (int64_t i = 0; i < 50; ++i)  // some duplicated points: exact ties at distance 0
      std::copy_n(f.data() + i * int64_t(D), int64_t(D), f.data() + (int64_t(N) - 1 - i) * int64_t(D));
    const Tensor t = Tensor::from({2, int64_t(N), int64_t(D)}, f);
    const Indices bounded = knn_fast(t, 20);
    CHECK(bounded.data == knn_fast(t, 20, KnnSelect::kOnePass).data);
    CHECK(bounded.data == knn_plain(t, 20).data);  // the plain tier's graph: the same distances, the same picks
  }
}

TEST_CASE("model: knn on NaN or infinite features returns in-range indices") {
  for (float bad : {NAN, INFINITY, 1e30f}) {
    std::vector<float> f(size_t(1000 * 3));
    for (size_t i = 0; i < f.size(); ++i) f[i] = float(i % 17);
    f[3 * 500 + 1] = bad;
    const Indices idx = knn(Tensor::from({1, 1000, 3}, f), 20);
    for (int64_t j : idx.data) CHECK((j >= 0 && j < 1000));
  }
}

TEST_CASE("model: the regular uv grid covers the unit square") {
  const std::vector<float> uv = grid_uv(100);
  CHECK(grid_rows(100) == 10);
  CHECK(grid_rows(10) == 2);
  CHECK(uv[0] == 0.0f);
  CHECK(uv[99] == 1.0f);
  CHECK(uv[100 + 99] == 1.0f);
  CHECK(uv[100 + 9] == 0.0f);
}

// The fixture's weights: tensor number k (state_dict order), element i = base + scale (2u − 1) with
// u = (splitmix64(k 2^32 + i) >> 11) / 2^53 — exact integer hashing, the same in numpy.
static void formula_weights(Module& m) {
  int k = 0;
  for (const StateEntry& e : m.state_dict()) {
    if (e.tensor.defined()) {
      const std::string leaf = e.name.substr(e.name.rfind('.') + 1);
      const bool bn = e.name.find(".bn") != std::string::npos || e.name.rfind("encoder.2", 0) == 0;
      double base = 0.0, scale = leaf == "weight" ? 0.035 : 0.01;
      if (bn && leaf == "weight") base = 1.0, scale = 0.02;
      if (bn && leaf == "running_mean") scale = 0.1;
      if (bn && leaf == "running_var") base = 1.0, scale = 0.2;
      Tensor t = e.tensor;
      for (int64_t i = 0; i < t.numel(); ++i) {
        const double u = double(splitmix64((uint64_t(k) << 32) + uint64_t(i)) >> 11) / 9007199254740992.0;
        t.data()[i] = float(base + scale * (2.0 * u - 1.0));
      }
    }
    ++k;
  }
}

// sum, sum of squares and three projections on cos(0.7 (r + 1) i + r), as make_fixtures.py.
static std::vector<double> projections(const float* g, int64_t n) {
  std::vector<double> p(5, 0.0);
  for (int64_t i = 0; i < n; ++i) {
    p[0] += g[i];
    p[1] += double(g[i]) * g[i];
    for (int r = 0; r < 3; ++r) p[size_t(2 + r)] += g[i] * std::cos(0.7 * (r + 1) * double(i) + r);
  }
  return p;
}

// Agreement "within tol relative" for a whole tensor: every element within tol of the tensor's
// largest magnitude (elementwise relative error is meaningless for entries near 0). A tensor whose
// reference is below 1e-4 of `global` (the largest gradient of the part) is zero in exact
// arithmetic or nearly — e.g. the bias of a conv feeding a BatchNorm in training mode — and holds
// rounding noise on both sides: then ours must be negligible too (below 1e-3 of `global`).
// Large tensors compare their sum of squares within 2 tol and projections within tol of |g| sqrt(n).
static void check_tensor(const float* got, int64_t n, const Fixture& fx, const std::string& full, const std::string& proj,
                         const std::string& what, double tol, double global = 0.0) {
  if (!full.empty()) {
    const Tensor want = fx.tensor(full);
    REQUIRE(want.numel() == n);
    double scale = 0.0, worst = 0.0, ours = 0.0;
    for (int64_t i = 0; i < n; ++i) scale = std::max(scale, double(std::abs(want.data()[i])));
    for (int64_t i = 0; i < n; ++i) worst = std::max(worst, double(std::abs(got[i] - want.data()[i])));
    for (int64_t i = 0; i < n; ++i) ours = std::max(ours, double(std::abs(got[i])));
    if (scale < 1e-4 * global)
      CHECK_MESSAGE(ours <= 1e-3 * global, what, ": ", ours, " where PyTorch has (near) zero, ", scale);
    else
      CHECK_MESSAGE(worst <= tol * scale, what, ": max difference ", worst, " for largest |value| ", scale);
    return;
  }
  const Tensor want = fx.tensor(proj);
  const std::vector<double> p = projections(got, n);
  const double bound = std::sqrt(double(want.data()[1])) * std::sqrt(double(n));
  CHECK_MESSAGE(std::abs(p[1] - want.data()[1]) <= 2 * tol * want.data()[1], what, ": sum of squares ", p[1], " vs ",
                want.data()[1]);
  for (int r : {0, 2, 3, 4})
    CHECK_MESSAGE(std::abs(p[size_t(r)] - want.data()[r]) <= tol * bound, what, ": projection ", r, " is ", p[size_t(r)],
                  ", PyTorch has ", want.data()[r]);
}

// Forward `run` on the fixture's input, backward with its R, compare output, every gradient and
// the running statistics of `part` under "model.<tag>." in the fixture.
static void check_part(const Fixture& fx, const std::string& tag, Module& part, const std::function<Tensor()>& run,
                       double tol) {
  const std::string pre = "model." + tag + ".";
  Tensor y = run();
  check_tensor(y.data(), y.numel(), fx, pre + "y", "", tag + " output", tol);
  y.backward(fx.tensor(pre + "R"));
  double global = 0.0;
  for (auto& [name, p] : part.named_parameters())
    if (p.numel() <= 20000) {
      const Tensor expected = fx.tensor(pre + "grad." + name);  // alive through the loop (ASan finding)
      for (float g : expected.values()) global = std::max(global, double(std::abs(g)));
    }
  for (auto& [name, p] : part.named_parameters()) {
    REQUIRE_MESSAGE(p.has_grad(), name, " has no gradient");
    const bool full = p.numel() <= 20000;
    check_tensor(p.grad().data(), p.numel(), fx, full ? pre + "grad." + name : "", full ? "" : pre + "proj." + name,
                 tag + " grad " + name, tol, global);
  }
  for (auto& [name, b] : part.named_buffers()) {
    const bool full = b.numel() <= 20000;
    check_tensor(b.data(), b.numel(), fx, full ? pre + "after." + name : "", full ? "" : pre + "after." + name,
                 tag + " " + name, tol);
  }
}

static std::unique_ptr<AutoEncoder> paper_model(int64_t points) {
  ModelConfig c = model_preset("paper");
  c.points = points;
  auto m = std::make_unique<AutoEncoder>(c);
  formula_weights(*m);
  m->train();
  return m;
}

// The encoder alone: its BatchNorm2d layers see B N k = 6000 values per channel, the fixture's
// input has no near-tie in any kNN or max selection, and qloss agrees within 1e-4.
TEST_CASE("parity: the paper model's DGCNN encoder, output and every gradient") {
  Fixture fx("model.safetensors");
  auto m = paper_model(100);
  check_part(fx, "encoder", m->encoder.dgcnn, [&] { return m->encoder.dgcnn.forward(fx.tensor("model.x")); }, 1e-4);
}

// The decoder alone on a given latent (chosen so that no ReLU input is a near-tie with 0), 25
// patches of 4 points on the uv grid: within 1e-4.
TEST_CASE("parity: the paper model's AtlasNet decoder, output and every gradient") {
  Fixture fx("model.safetensors");
  auto m = paper_model(100);
  check_part(fx, "decoder", m->decoder, [&] { return m->decoder.forward(fx.tensor("model.decoder.z"), nullptr); }, 1e-4);
}

// The whole model in training mode. Its BatchNorm1d normalises each latent channel over only 3
// samples whose spread is about 1/100 of their value, so the encoder's float32 rounding (1e-6
// relative, as the test above shows) is amplified ~100x in the normalised latent, and again by the
// 4-point patches' BatchNorms, and ReLU inputs near 0 may then switch; end to end qloss agrees
// with PyTorch within 2e-2 of each tensor's scale — a wiring error would be off by O(1).
TEST_CASE("parity: the whole paper model in training mode, output, gradients and running statistics") {
  Fixture fx("model.safetensors");
  auto m = paper_model(100);
  check_part(fx, "full", *m, [&] { return m->forward(fx.tensor("model.x"), nullptr); }, 2e-2);
}

}  // namespace qloss::test
