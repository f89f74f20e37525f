// test_parity_nn.cpp: layers and Adam against PyTorch 1.13 (fixtures nn_layers.safetensors and
// adam.safetensors from tests/fixtures/make_fixtures.py).
// Tolerances: outputs and gradients rtol 1e-5 / atol 1e-5 (float32 products summed in another
// order); running statistics rtol 1e-6; Adam parameters rtol 1e-6 / atol 1e-7 after three steps.
#include <doctest/doctest.h>

#include "core/kernels.h"
#include "nn/adam.h"
#include "nn/batchnorm.h"
#include "nn/layers.h"
#include "tests/fixture.h"

namespace qloss::test {

// Copies the fixture's parameters and float buffers into the module, runs forward on the fixture
// input, backward with its R, and compares output, every gradient and the buffers afterwards — in
// each tier (core/kernels.h): the plain layers and the fast tier's one-op versions.
template <class M>
static void check_layer_in(const Fixture& fx, const std::string& prefix, M& layer) {
  for (auto& [name, p] : layer.named_parameters()) p.values() = fx.tensor(prefix + "." + name).values();
  for (auto& [name, b] : layer.named_buffers()) b.values() = fx.tensor(prefix + ".before_" + name).values();
  Tensor x = fx.tensor(prefix + ".x", true);
  Tensor y = layer.forward(x);
  check_close(y, fx.tensor(prefix + ".y"), prefix + " output", 1e-5, 1e-5);
  y.backward(fx.tensor(prefix + ".R"));
  check_grad_close(x, fx.tensor(prefix + ".grad_x"), prefix + " grad x", 1e-5, 1e-5);
  for (auto& [name, p] : layer.named_parameters())
    check_grad_close(p, fx.tensor(prefix + ".grad_" + name), prefix + " grad " + name, 1e-5, 1e-5);
  for (auto& [name, b] : layer.named_buffers())
    check_close(b, fx.tensor(prefix + ".after_" + name), prefix + " " + name, 1e-6, 1e-7);
}

template <class M>
static void check_layer(const Fixture& fx, const std::string& prefix, M& layer) {
  for (const Kernels tier : {Kernels::plain, Kernels::fast}) {
    CAPTURE(kernels_name(tier));
    KernelsScope scope(tier);
    layer.zero_grad();
    check_layer_in(fx, prefix, layer);
  }
}

TEST_CASE("parity: Linear") {
  Fixture fx("nn_layers.safetensors");
  Linear l(7, 5);
  check_layer(fx, "linear", l);
}

TEST_CASE("parity: pointwise Conv1d with bias") {
  Fixture fx("nn_layers.safetensors");
  Conv1d c(6, 4);
  check_layer(fx, "conv1d", c);
}

TEST_CASE("parity: pointwise Conv2d without bias") {
  Fixture fx("nn_layers.safetensors");
  Conv2d c(6, 4, false);
  check_layer(fx, "conv2d", c);
}

TEST_CASE("parity: BatchNorm1d and BatchNorm2d, train and eval") {
  Fixture fx("nn_layers.safetensors");
  for (const char* name : {"bn1d_train_2d", "bn1d_train_3d", "bn1d_eval"}) {
    BatchNorm1d bn(6);
    if (std::string(name).find("eval") != std::string::npos) bn.eval();
    check_layer(fx, name, bn);
  }
  for (const char* name : {"bn2d_train", "bn2d_eval"}) {
    BatchNorm2d bn(5);
    if (std::string(name).find("eval") != std::string::npos) bn.eval();
    check_layer(fx, name, bn);
  }
}

TEST_CASE("parity: three Adam steps, with and without weight decay") {
  Fixture fx("adam.safetensors");
  for (const std::string tag : {"adam", "adam_wd"}) {
    Tensor p = fx.tensor(tag + ".p0", true);
    Adam opt({{"p", p}}, AdamOptions{1e-2, 0.9, 0.999, 1e-8, tag == "adam" ? 0.0 : 0.01});
    for (int step = 1; step <= 3; ++step) {
      opt.zero_grad();
      const std::vector<float> g = fx.tensor(tag + ".g" + std::to_string(step)).values();
      std::copy(g.begin(), g.end(), p.grad_data());
      opt.step();
      check_close(p, fx.tensor(tag + ".p" + std::to_string(step)), tag + " step " + std::to_string(step), 1e-6, 1e-7);
    }
    check_close(opt.slots()[0].exp_avg.data(), p.shape(), fx.tensor(tag + ".exp_avg"), tag + " exp_avg", 1e-6, 1e-8);
    check_close(opt.slots()[0].exp_avg_sq.data(), p.shape(), fx.tensor(tag + ".exp_avg_sq"), tag + " exp_avg_sq", 1e-6,
                1e-10);
  }
}

}  // namespace qloss::test
