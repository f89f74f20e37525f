// test_layers.cpp: the fast tier's BatchNorm op (batch_norm_fused) against the plain one
// (batch_norm), Linear's one-op forward against the plain tier's composition, module names and
// parameter counts, initialisation, Adam, the NaN scan, StepLR.
// The layers' gradchecks are rows of test_gradcheck_nn.cpp.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "core/autograd.h"
#include "core/kernels.h"
#include "core/fast/wave_sweep.h"
#include "nn/adam.h"
#include "nn/batchnorm.h"
#include "nn/fast/batch_norm_fused.h"
#include "nn/fast/bn_kernels.h"
#include "nn/finite.h"
#include "nn/layers.h"
#include "tests/core/gradcheck.h"

namespace qloss::test {

// The two compute the same dot products and need not round alike (separate ops, separate
// passes), so each value is compared within 1e-5 of its terms' magnitudes —
// Σ |a_k b_k|, the scale of a dot product's rounding — not of the value, which may cancel to ~0.
TEST_CASE("Linear: the one-op forward equals its composition, with and without bias") {
  Rng rng(14, 0);
  for (bool with_bias : {true, false}) {
    const int64_t B = 5, In = 37, Out = 300;  // wider than one 256-column GEMM tile
    Linear lin(In, Out, with_bias);
    init_parameters(lin, InitScheme::PyTorch, rng);
    Tensor x1 = random_input({B, In}, Domain::Any, rng), x2 = detach(x1).set_requires_grad(true);
    Tensor fused = lin.forward(x1);
    std::vector<float> R(size_t(fused.numel()));
    for (float& r : R) r = rng.normal();
    fused.backward(Tensor::from(fused.shape(), R));
    const std::vector<float> gw = lin.weight.grad(), gb = with_bias ? lin.bias.grad() : std::vector<float>{};
    REQUIRE(gw.size() == size_t(Out * In));
    REQUIRE(gb.size() == (with_bias ? size_t(Out) : 0u));
    lin.zero_grad();
    KernelsScope plain(Kernels::plain);  // matmul(x, Wᵀ) + b
    Tensor composed = lin.forward(x2);
    composed.backward(Tensor::from(composed.shape(), R));
    const float *x = x1.data(), *w = lin.weight.data();
    auto close = [](float a, float b, double magnitude) { return std::abs(double(a) - double(b)) <= 1e-5 * magnitude; };
    for (int64_t b = 0; b < B; ++b)
      for (int64_t j = 0; j < Out; ++j) {  // y = x wᵀ + bias
        double m = with_bias ? std::abs(double(lin.bias.data()[j])) : 0.0;
        for (int64_t k = 0; k < In; ++k) m += std::abs(double(x[b * In + k]) * w[j * In + k]);
        REQUIRE(close(fused.data()[b * Out + j], composed.data()[b * Out + j], m));
      }
    for (int64_t b = 0; b < B; ++b)
      for (int64_t k = 0; k < In; ++k) {  // dx = R w
        double m = 0.0;
        for (int64_t j = 0; j < Out; ++j) m += std::abs(double(R[size_t(b * Out + j)]) * w[j * In + k]);
        REQUIRE(close(x1.grad()[size_t(b * In + k)], x2.grad()[size_t(b * In + k)], m));
      }
    for (int64_t j = 0; j < Out; ++j) {
      double mb = 0.0;
      for (int64_t k = 0; k < In; ++k) {  // dw = Rᵀ x
        double m = 0.0;
        for (int64_t b = 0; b < B; ++b) m += std::abs(double(R[size_t(b * Out + j)]) * x[b * In + k]);
        REQUIRE(close(gw[size_t(j * In + k)], lin.weight.grad()[size_t(j * In + k)], m));
      }
      for (int64_t b = 0; b < B; ++b) mb += std::abs(double(R[size_t(b * Out + j)]));
      if (with_bias) REQUIRE(close(gb[size_t(j)], lin.bias.grad()[size_t(j)], mb));  // db = Σ_b R
    }
  }
}

TEST_CASE("batch_norm: the fast tier's op equals the plain one, running statistics included") {
  Rng rng(13, 0);
  Tensor x1 = random_input({4, 6, 7, 3}, Domain::Any, rng), x2 = detach(x1).set_requires_grad(true);
  Tensor w1 = random_input({6}, Domain::Positive, rng), w2 = detach(w1).set_requires_grad(true);
  Tensor b1 = random_input({6}, Domain::Any, rng), b2 = detach(b1).set_requires_grad(true);
  Tensor rm1 = Tensor::zeros({6}), rv1 = Tensor::full({6}, 1.0f), rm2 = Tensor::zeros({6}), rv2 = Tensor::full({6}, 1.0f);
  const BnLayer layer{6, w1.data(), b1.data(), rm1.data(), rv1.data(), nullptr, 0.1f, 1e-5f, true};
  Tensor fused = batch_norm_fused(x1, w1, b1, layer), composed = batch_norm(x2, w2, b2, rm2, rv2, true, 0.1f, 1e-5f);
  for (int64_t c = 0; c < 6; ++c) {
    CHECK(rm1.data()[c] == doctest::Approx(rm2.data()[c]).epsilon(1e-6));
    CHECK(rv1.data()[c] == doctest::Approx(rv2.data()[c]).epsilon(1e-6));
  }
  std::vector<float> R(size_t(fused.numel()));
  for (float& r : R) r = rng.normal();
  fused.backward(Tensor::from(fused.shape(), R));
  composed.backward(Tensor::from(composed.shape(), R));
  for (int64_t i = 0; i < fused.numel(); ++i) REQUIRE(fused.data()[i] == doctest::Approx(composed.data()[i]).epsilon(1e-4));
  for (int64_t i = 0; i < x1.numel(); ++i) REQUIRE(x1.grad()[size_t(i)] == doctest::Approx(x2.grad()[size_t(i)]).epsilon(1e-3).scale(1));
  for (int64_t i = 0; i < 6; ++i) {
    CHECK(w1.grad()[size_t(i)] == doctest::Approx(w2.grad()[size_t(i)]).epsilon(1e-4));
    CHECK(b1.grad()[size_t(i)] == doctest::Approx(b2.grad()[size_t(i)]).epsilon(1e-4));
  }
}

TEST_CASE("batch_norm: errors name the shapes") {
  BatchNorm1d bn(4);
  CHECK_THROWS_WITH(bn.forward(Tensor::zeros({2, 5})), doctest::Contains("has 5 channels but the layer has 4"));
  CHECK_THROWS_WITH(bn.forward(Tensor::zeros({1, 4})), doctest::Contains("more than one value per channel"));
  BatchNorm2d bn2(4);
  CHECK_THROWS_WITH(bn2.forward(Tensor::zeros({2, 4, 3})), doctest::Contains("BatchNorm2d expects (B, C, H, W)"));
}

struct Block : Module {
  Conv1d conv1{3, 8};
  BatchNorm1d bn1{8};
  Linear fc{8, 2, false};
  Block() {
    register_module("conv1", conv1);
    register_module("bn1", bn1);
    register_module("fc", fc);
  }
};

TEST_CASE("module: state names, counts and modes follow PyTorch") {
  Block m;
  std::vector<std::string> names;
  for (auto& [n, t] : m.named_parameters()) names.push_back(n);
  CHECK(names == std::vector<std::string>{"conv1.weight", "conv1.bias", "bn1.weight", "bn1.bias", "fc.weight"});
  CHECK(m.named_buffers()[1].first == "bn1.running_var");
  std::vector<std::string> state;
  for (const StateEntry& e : m.state_dict()) state.push_back(e.name);
  CHECK(state == std::vector<std::string>{"conv1.weight", "conv1.bias", "bn1.weight", "bn1.bias", "bn1.running_mean",
                                          "bn1.running_var", "bn1.num_batches_tracked", "fc.weight"});
  CHECK(m.parameter_count() == 3 * 8 + 8 + 8 + 8 + 16);
  m.eval();
  CHECK_FALSE(m.bn1.is_training());
  m.train();
  m.bn1.forward(Tensor::zeros({2, 8, 3}));
  CHECK(m.bn1.num_batches_tracked == 1);
}

TEST_CASE("init: both schemes are seeded and follow their distributions") {
  Block a, b;
  Rng r1(7, 0), r2(7, 0);
  init_parameters(a, InitScheme::Paper, r1);
  init_parameters(b, InitScheme::Paper, r2);
  CHECK(a.conv1.weight.values() == b.conv1.weight.values());
  double s = 0, ss = 0;
  Conv2d big(256, 256, false);
  Rng r3(8, 0);
  init_parameters(big, InitScheme::Paper, r3);
  for (float v : big.weight.values()) s += v, ss += double(v) * v;
  const double n = double(big.weight.numel()), mu = s / n, sd = std::sqrt(ss / n - mu * mu);
  CHECK(std::abs(mu) < 1e-3);
  CHECK(sd == doctest::Approx(0.02).epsilon(0.02));
  init_parameters(big, InitScheme::PyTorch, r3);
  const float bound = 1.0f / 16.0f;
  float lo = 1, hi = -1;
  for (float v : big.weight.values()) lo = std::min(lo, v), hi = std::max(hi, v);
  CHECK(lo >= -bound);
  CHECK(hi <= bound);
  CHECK(hi > 0.99f * bound);
}

TEST_CASE("adam: updates from a backward hook equal backward then step(), bit for bit") {
  std::vector<std::vector<float>> after[2];
  for (int hooked = 0; hooked < 2; ++hooked) {
    Rng rng(14, 0);
    Linear l1(5, 7), l2(7, 3);
    init_parameters(l1, InitScheme::PyTorch, rng);
    init_parameters(l2, InitScheme::PyTorch, rng);
    std::vector<std::pair<std::string, Tensor>> params = l1.named_parameters();
    for (auto& p : l2.named_parameters()) params.push_back(p);
    Adam opt(params, AdamOptions{1e-2, 0.9, 0.999, 1e-8, 1e-3});
    for (int step = 0; step < 3; ++step) {
      Tensor x = random_input({4, 5}, Domain::Any, rng).set_requires_grad(false);
      Tensor loss = sum(square(l2.forward(relu(l1.forward(x)))));
      opt.zero_grad();
      if (hooked) {
        opt.begin_step();
        backward(loss, [&](TensorImpl& leaf) {
          const int64_t s = opt.slot_of(&leaf);
          REQUIRE(s >= 0);
          opt.update(size_t(s));
        });
      } else {
        loss.backward();
        opt.step();
      }
    }
    for (auto& s : opt.slots()) after[hooked].push_back(s.param.values());
  }
  CHECK(after[0] == after[1]);
}

TEST_CASE("finite: first_non_finite finds the first NaN or Inf anywhere in a block") {
  std::vector<float> v(3000, 1.5f);
  CHECK(first_non_finite(v.data(), int64_t(v.size())) == -1);
  CHECK(first_non_finite(v.data(), 0) == -1);
  for (int64_t at : {0, 1023, 1024, 2999})
    for (float bad : {NAN, INFINITY, -INFINITY}) {
      std::vector<float> w = v;
      w[size_t(at)] = bad;
      if (at < 2999) w[2999] = NAN;  // a later one does not hide the first
      CHECK(first_non_finite(w.data(), int64_t(w.size())) == at);
    }
  v[5] = 3.4e38f;  // large but finite
  CHECK(first_non_finite(v.data(), int64_t(v.size())) == -1);
}

TEST_CASE("adam: StepLR decays by gamma every step_size epochs") {
  CHECK(step_lr(1e-3, 0, 100, 0.8) == 1e-3);
  CHECK(step_lr(1e-3, 99, 100, 0.8) == 1e-3);
  CHECK(step_lr(1e-3, 100, 100, 0.8) == doctest::Approx(8e-4));
  CHECK(step_lr(1e-3, 250, 100, 0.8) == doctest::Approx(6.4e-4));
  CHECK_THROWS_WITH(Adam({}, AdamOptions{0.0}), doctest::Contains("learning rate must be > 0"));
}

}  // namespace qloss::test
