// test_fused.cpp: the fast tier's fused ops — EdgeConv, the encoder head, the decoder's first and
// hidden layers — against the plain tier's layers, composed from core ops (outputs, every
// gradient, running statistics, train and eval). Their gradchecks are rows of test_gradcheck_nn.cpp.
#include <doctest/doctest.h>

#include "core/autograd.h"
#include "core/ops.h"
#include "nn/atlasnet.h"
#include "nn/fast/bn_relu_conv.h"
#include "nn/edge_conv.h"
#include "nn/fast/edge_conv_fused.h"
#include "nn/fast/patch_fused.h"
#include "core/kernels.h"
#include "nn/layers.h"
#include "nn/knn.h"
#include "tests/core/gradcheck.h"
#include "tests/fixture.h"
#include "tests/nn/layer_fixture.h"

namespace qloss::test {

// After the same backward through the fused op (layer a, input xa) and its composition (b, xb):
// the same input, conv and BN gradients and the same running statistics.
static void check_same_gradients(const Tensor& xa, const Tensor& xb, const Layer& a, const Layer& b) {
  check_close(grad_of(xa), grad_of(xb), "input gradient", 1e-4, 1e-5);
  check_close(grad_of(a.conv.weight), grad_of(b.conv.weight), "conv weight gradient", 1e-4, 1e-5);
  check_close(grad_of(a.bn.weight), grad_of(b.bn.weight), "BN weight gradient", 1e-4, 1e-5);
  check_close(grad_of(a.bn.bias), grad_of(b.bn.bias), "BN bias gradient", 1e-4, 1e-5);
  check_close(a.bn.running_mean, b.bn.running_mean, "running mean", 1e-6, 1e-7);
  check_close(a.bn.running_var, b.bn.running_var, "running var", 1e-6, 1e-7);
  CHECK(a.bn.num_batches_tracked == b.bn.num_batches_tracked);
}

TEST_CASE("edge_conv: the fused layer equals the plain one (train and eval, outputs, gradients, statistics)") {
  // C = 6: the per-channel code alone; C = 13: one block of 8 channels in vector registers, then 5.
  for (const bool training : {true, false})
    for (const auto& [D, C] : {std::pair<int64_t, int64_t>{3, 6}, {5, 6}, {3, 13}, {4, 16}}) {
      CAPTURE(training);
      CAPTURE(D);
      CAPTURE(C);
      const int64_t B = 2, N = 14, k = 4;
      Rng rng(40 + uint64_t(D + C), training);
      const std::vector<float> values = normal_values(B * N * D, rng), R = normal_values(B * N * C, rng);
      Tensor f1 = as_tensor(values, {B, N, D}).set_requires_grad(true), f2 = as_tensor(values, {B, N, D}).set_requires_grad(true);
      const Indices graph = knn(f1, k);
      Layer a(2 * D, C, 7), b(2 * D, C, 7);
      b.copy_from(a);
      a.train(training);
      b.train(training);
      Tensor fused = edge_conv(f1, graph, a.conv, a.bn, 0.2f);                               // (B, N, C)
      Tensor composed = edge_conv_plain(f2, graph, b.conv, b.bn, 0.2f);                     // (B, N, C)
      check_close(fused, composed, "output", 1e-5, 1e-5);
      fused.backward(as_tensor(R, fused.shape()));
      {
        KernelsScope plain(Kernels::plain);  // the plain layers' backward, plain products included
        composed.backward(as_tensor(R, composed.shape()));
      }
      check_same_gradients(f1, f2, a, b);
    }
}

TEST_CASE("conv_bn_lrelu_max: the fused head equals the plain one (train and eval)") {
  for (const bool training : {true, false})
    for (const int64_t C : {7, 19}) {
      CAPTURE(training);
      CAPTURE(C);
      const int64_t B = 3, N = 9, D = 5;
      Rng rng(50 + uint64_t(C), training);
      const std::vector<float> values = normal_values(B * N * D, rng), R = normal_values(B * C, rng);
      Tensor x1 = as_tensor(values, {B, N, D}).set_requires_grad(true), x2 = as_tensor(values, {B, N, D}).set_requires_grad(true);
      Layer a(D, C, 8), b(D, C, 8);
      b.copy_from(a);
      a.train(training);
      b.train(training);
      Tensor fused = conv_bn_lrelu_max(x1, a.conv, a.bn, 0.2f), composed = encoder_head_plain(x2, b.conv, b.bn, 0.2f);
      check_close(fused, composed, "output", 1e-5, 1e-5);
      fused.backward(as_tensor(R, fused.shape()));
      composed.backward(as_tensor(R, composed.shape()));
      check_same_gradients(x1, x2, a, b);
    }
}

TEST_CASE("patch_input: the factored first decoder layer equals conv on [uv, z]") {
  const int64_t B = 3, M = 5, L = 6, C = 4;
  Rng rng(70, 0);
  Conv1d conv(L + 2, C);
  init_parameters(conv, InitScheme::PyTorch, rng);
  const std::vector<float> uvv = normal_values(2 * B * M, rng), zv = normal_values(B * L, rng),
                           R = normal_values(C * B * M, rng);
  Tensor uv1 = as_tensor(uvv, {1, 2, B * M}).set_requires_grad(true), uv2 = as_tensor(uvv, {1, 2, B * M}).set_requires_grad(true);
  Tensor z1 = as_tensor(zv, {B, L}).set_requires_grad(true), z2 = as_tensor(zv, {B, L}).set_requires_grad(true);
  Tensor fused = patch_input(uv1, z1, conv);
  fused.backward(as_tensor(R, fused.shape()));
  const Tensor gw = grad_of(conv.weight), gb = grad_of(conv.bias);
  conv.weight.zero_grad();
  conv.bias.zero_grad();
  KernelsScope plain(Kernels::plain);  // conv on [uv; z], the plain patch's first layer
  Tensor composed = conv.forward(with_latent(uv2, z2));
  composed.backward(as_tensor(R, composed.shape()));
  check_close(fused, composed, "output", 1e-5, 1e-6);
  check_close(grad_of(uv1), grad_of(uv2), "uv gradient", 1e-4, 1e-6);
  check_close(grad_of(z1), grad_of(z2), "latent gradient", 1e-4, 1e-6);
  check_close(gw, grad_of(conv.weight), "weight gradient", 1e-4, 1e-6);
  check_close(gb, grad_of(conv.bias), "bias gradient", 1e-4, 1e-6);
}

// Bit for bit: patch_front recomputes conv1's output in the backward with the same kernel that
// made it, and runs the two ops' kernels in their order.
TEST_CASE("patch_front: the patch's front gives the bits of patch_input then bn_relu_conv (train and eval)") {
  for (const bool training : {true, false}) {
    CAPTURE(training);
    const int64_t B = 3, M = 20, L = 9, C = 12, Cout = 5;
    Rng rng(95, training);
    Conv1d conv1(L + 2, C), conv2(C, Cout);
    init_parameters(conv1, InitScheme::PyTorch, rng);
    init_parameters(conv2, InitScheme::PyTorch, rng);
    BatchNorm1d bn1(C), bn2(C);
    randomise_bn(bn1, rng);
    copy_bn(bn2, bn1);
    bn1.train(training);
    bn2.train(training);
    const std::vector<float> uvv = normal_values(2 * B * M, rng), zv = normal_values(B * L, rng),
                             R = normal_values(Cout * B * M, rng);
    Tensor z1 = as_tensor(zv, {B, L}).set_requires_grad(true), z2 = as_tensor(zv, {B, L}).set_requires_grad(true);
    std::vector<Tensor> grads;
    Tensor fused = patch_front(as_tensor(uvv, {1, 2, B * M}), z1, conv1, bn1, conv2);
    fused.backward(as_tensor(R, fused.shape()));
    for (Tensor* p : {&conv1.weight, &conv1.bias, &conv2.weight, &conv2.bias}) {
      grads.push_back(grad_of(*p));
      p->zero_grad();
    }
    Tensor composed = bn_relu_conv(patch_input(as_tensor(uvv, {1, 2, B * M}), z2, conv1), bn2, conv2, B);
    composed.backward(as_tensor(R, composed.shape()));
    CHECK(fused.values() == composed.values());
    CHECK(grad_of(z1).values() == grad_of(z2).values());
    CHECK(grads[0].values() == grad_of(conv1.weight).values());
    CHECK(grads[1].values() == grad_of(conv1.bias).values());
    CHECK(grads[2].values() == grad_of(conv2.weight).values());
    CHECK(grads[3].values() == grad_of(conv2.bias).values());
    CHECK(grad_of(bn1.weight).values() == grad_of(bn2.weight).values());
    CHECK(grad_of(bn1.bias).values() == grad_of(bn2.bias).values());
    CHECK(bn1.running_mean.values() == bn2.running_mean.values());
    CHECK(bn1.running_var.values() == bn2.running_var.values());
  }
}

TEST_CASE("bn_relu_conv: the fused decoder layer equals conv(relu(bn(x))) (train and eval)") {
  for (const bool training : {true, false}) {
    CAPTURE(training);
    const int64_t B = 2, C = 6, L = 7, Cout = 4;
    Rng rng(80, training);
    const std::vector<float> values = normal_values(B * C * L, rng), R = normal_values(B * Cout * L, rng);
    Tensor x1 = as_tensor(values, {B, C, L}).set_requires_grad(true), x2 = as_tensor(values, {B, C, L}).set_requires_grad(true);
    BatchNorm1d bn1(C), bn2(C);
    Conv1d conv(C, Cout);
    init_parameters(conv, InitScheme::PyTorch, rng);
    randomise_bn(bn1, rng);
    copy_bn(bn2, bn1);
    bn1.train(training);
    bn2.train(training);
    Tensor fused = bn_relu_conv(x1, bn1, conv);
    fused.backward(as_tensor(R, fused.shape()));
    const Tensor gw = grad_of(conv.weight), gb = grad_of(conv.bias);
    conv.weight.zero_grad();
    conv.bias.zero_grad();
    KernelsScope plain(Kernels::plain);
    Tensor composed = conv.forward(relu(bn2.forward(x2)));
    composed.backward(as_tensor(R, composed.shape()));
    check_close(fused, composed, "output", 1e-5, 1e-6);
    check_close(grad_of(x1), grad_of(x2), "input gradient", 1e-4, 1e-6);
    check_close(gw, grad_of(conv.weight), "conv weight gradient", 1e-4, 1e-6);
    check_close(gb, grad_of(conv.bias), "conv bias gradient", 1e-4, 1e-6);
    check_close(grad_of(bn1.weight), grad_of(bn2.weight), "BN weight gradient", 1e-4, 1e-6);
    check_close(grad_of(bn1.bias), grad_of(bn2.bias), "BN bias gradient", 1e-4, 1e-6);
    check_close(bn1.running_mean, bn2.running_mean, "running mean", 1e-6, 1e-7);
    check_close(bn1.running_var, bn2.running_var, "running var", 1e-6, 1e-7);
    CHECK(bn1.num_batches_tracked == bn2.num_batches_tracked);
  }
}

TEST_CASE("edge_conv: bad shapes and indices are errors") {
  Layer l(6, 4, 1);
  Tensor f = Tensor::zeros({1, 5, 3});
  Indices bad{Shape{1, 5, 2}, std::vector<int64_t>(10, 7)};
  CHECK_THROWS_WITH(edge_conv(f, bad, l.conv, l.bn, 0.2f), doctest::Contains("out of range"));
  // One bad index, negative, in the second shape's last edge: found after the per-shape loop.
  Tensor f2 = Tensor::zeros({2, 5, 3});
  Indices last{Shape{2, 5, 2}, std::vector<int64_t>(20, 1)};
  last.data[19] = -3;
  CHECK_THROWS_WITH(edge_conv(f2, last, l.conv, l.bn, 0.2f), doctest::Contains("index -3 out of range [0, 5)"));
  Tensor g = Tensor::zeros({1, 5, 4});
  Indices ok{Shape{1, 5, 2}, std::vector<int64_t>(10, 0)};
  CHECK_THROWS_WITH(edge_conv(g, ok, l.conv, l.bn, 0.2f), doctest::Contains("do not fit"));
}

}  // namespace qloss::test
