// test_gradcheck_nn.cpp: one table, one row per check of an op of nn/ (core/op_list.h), each row
// naming its op — the graph it checks must hold that op — and a test that every op of nn/ has a
// row. The layers' other tests: test_layers.cpp (BatchNorm, Linear), test_fused.cpp (fused = plain).
#include <doctest/doctest.h>

#include <functional>

#include "nn/atlasnet.h"
#include "nn/batchnorm.h"
#include "nn/fast/bn_relu_conv.h"
#include "nn/edge_conv.h"
#include "nn/fast/batch_norm_fused.h"
#include "nn/fast/bn_kernels.h"
#include "nn/fast/edge_conv_fused.h"
#include "nn/fast/patch_fused.h"
#include "nn/layers.h"
#include "nn/knn.h"
#include "tests/core/gradcheck.h"
#include "tests/nn/layer_fixture.h"

namespace qloss::test {

using V = const std::vector<Tensor>&;

static void batch_norm_row(Op op, bool training) {
  Rng rng(11, training);
  Tensor x = random_input({4, 3, 5}, Domain::Any, rng), w = random_input({3}, Domain::Positive, rng),
         b = random_input({3}, Domain::Any, rng);
  Tensor rm = Tensor::from({3}, {0.1f, -0.2f, 0.3f}), rv = Tensor::from({3}, {0.5f, 1.5f, 2.0f});
  if (op == Op::batch_norm)
    gradcheck([&](V in) { return batch_norm(in[0], in[1], in[2], rm, rv, training, 0.1f, 1e-5f); }, {x, w, b}, 21,
              1e-2f, 2e-3, 1e-2, op);
  else  // the fast tier's
    gradcheck([&](V in) {
      return batch_norm_fused(in[0], in[1], in[2], BnLayer{3, in[1].data(), in[2].data(), rm.data(), rv.data(), nullptr,
                                                           0.1f, 1e-5f, training});
    }, {x, w, b}, 21, 1e-2f, 2e-3, 1e-2, op);
}

// Linear, Conv1d and Conv2d drawn in one sequence: row `which` checks one of them.
static void pointwise_row(Op op, int which) {
  Rng rng(12, 0);
  Linear lin(4, 3);
  Conv1d c1(3, 2);
  Conv2d c2(3, 2, false);
  for (Module* m : std::vector<Module*>{&lin, &c1, &c2}) init_parameters(*m, InitScheme::PyTorch, rng);
  const Tensor xl = random_input({2, 4}, Domain::Any, rng), x1 = random_input({2, 3, 5}, Domain::Any, rng),
               x2 = random_input({2, 3, 2, 4}, Domain::Any, rng);
  if (which == 0) gradcheck([&](V in) { return lin.forward(in[0]); }, {xl, lin.weight, lin.bias}, 31, 1e-2f, 2e-3, 1e-2, op);
  if (which == 1) gradcheck([&](V in) { return c1.forward(in[0]); }, {x1, c1.weight, c1.bias}, 32, 1e-2f, 2e-3, 1e-2, op);
  if (which == 2) gradcheck([&](V in) { return c2.forward(in[0]); }, {x2, c2.weight}, 33, 1e-2f, 2e-3, 1e-2, op);
}

// EdgeConv on a fixed graph (no gradient flows through the selection), and the head.
static void encoder_row(Op op, bool training) {
  Rng rng(60, training);
  Tensor f = random_input({2, 8, 3}, Domain::Any, rng);
  const Indices graph = knn(f, 3);
  Layer e(6, 4, 9), h(3, 5, 10);
  e.train(training);
  h.train(training);
  Tensor x = random_input({2, 6, 3}, Domain::Any, rng);
  // The BN running statistics change at every training forward; the finite differences do not
  // care (the output uses the batch statistics), and eval keeps them fixed.
  if (op == Op::edge_conv)
    gradcheck([&](V in) { return edge_conv(in[0], graph, e.conv, e.bn, 0.2f); }, {f, e.conv.weight, e.bn.weight, e.bn.bias},
              61, 1e-3f, 2e-3, 2e-2, op);
  else
    gradcheck([&](V in) { return conv_bn_lrelu_max(in[0], h.conv, h.bn, 0.2f); }, {x, h.conv.weight, h.bn.weight, h.bn.bias},
              62, 1e-3f, 2e-3, 2e-2, op);
}

static void patch_input_row(Op op) {
  const int64_t B = 3, M = 5, L = 6, C = 4;
  Rng rng(71, 0);
  Conv1d conv(L + 2, C);
  init_parameters(conv, InitScheme::PyTorch, rng);
  gradcheck([&](V in) { return patch_input(in[0], in[1], conv); },
            {random_input({1, 2, B * M}, Domain::Any, rng), random_input({B, L}, Domain::Any, rng), conv.weight, conv.bias},
            71, 1e-2f, 2e-3, 1e-2, op);
}

static void bn_relu_conv_row(Op op, bool training) {
  const int64_t B = 2, C = 6, L = 7, Cout = 4;
  Rng rng(80, training);
  normal_values(B * C * L + B * Cout * L, rng);  // the draws test_fused.cpp compares with
  BatchNorm1d bn(C);
  Conv1d conv(C, Cout);
  init_parameters(conv, InitScheme::PyTorch, rng);
  randomise_bn(bn, rng);
  bn.train(training);
  gradcheck([&](V in) { return bn_relu_conv(in[0], bn, conv); },
            {random_input({B, C, L}, Domain::Any, rng), conv.weight, conv.bias, bn.weight, bn.bias}, 81, 1e-3f, 2e-3,
            2e-2, op);
}

static void patch_front_row(Op op, bool training) {
  const int64_t B = 3, M = 4, L = 5, C = 6, Cout = 4;
  Rng rng(90, training);
  Conv1d conv1(L + 2, C), conv2(C, Cout);
  BatchNorm1d bn(C);
  init_parameters(conv1, InitScheme::PyTorch, rng);
  init_parameters(conv2, InitScheme::PyTorch, rng);
  randomise_bn(bn, rng);
  bn.train(training);
  gradcheck([&](V in) { return patch_front(in[0], in[1], conv1, bn, conv2); },
            {random_input({1, 2, B * M}, Domain::Any, rng), random_input({B, L}, Domain::Any, rng), conv1.weight,
             conv1.bias, bn.weight, bn.bias, conv2.weight, conv2.bias},
            91, 1e-3f, 2e-3, 2e-2, op);
}

struct NnRow {
  Op op;
  const char* name;
  std::function<void(Op)> run;
};

static const std::vector<NnRow>& nn_rows() {
  static const std::vector<NnRow> table = {
      {Op::batch_norm, "batch_norm train", [](Op op) { batch_norm_row(op, true); }},
      {Op::batch_norm, "batch_norm eval", [](Op op) { batch_norm_row(op, false); }},
      {Op::batch_norm_fused, "batch_norm_fused train", [](Op op) { batch_norm_row(op, true); }},
      {Op::batch_norm_fused, "batch_norm_fused eval", [](Op op) { batch_norm_row(op, false); }},
      {Op::linear, "Linear", [](Op op) { pointwise_row(op, 0); }},
      {Op::conv1x1, "Conv1d", [](Op op) { pointwise_row(op, 1); }},
      {Op::conv1x1, "Conv2d", [](Op op) { pointwise_row(op, 2); }},
      {Op::edge_conv, "edge_conv train", [](Op op) { encoder_row(op, true); }},
      {Op::edge_conv, "edge_conv eval", [](Op op) { encoder_row(op, false); }},
      {Op::conv_bn_lrelu_max, "conv_bn_lrelu_max train", [](Op op) { encoder_row(op, true); }},
      {Op::conv_bn_lrelu_max, "conv_bn_lrelu_max eval", [](Op op) { encoder_row(op, false); }},
      {Op::patch_input, "patch_input", [](Op op) { patch_input_row(op); }},
      {Op::bn_relu_conv, "bn_relu_conv train", [](Op op) { bn_relu_conv_row(op, true); }},
      {Op::bn_relu_conv, "bn_relu_conv eval", [](Op op) { bn_relu_conv_row(op, false); }},
      {Op::patch_front, "patch_front train", [](Op op) { patch_front_row(op, true); }},
      {Op::patch_front, "patch_front eval", [](Op op) { patch_front_row(op, false); }},
  };
  return table;
}

TEST_CASE("gradcheck: every op of nn/") {
  for (const NnRow& row : nn_rows()) {
    SUBCASE(row.name) { row.run(row.op); }
  }
}

TEST_CASE("gradcheck: every op of nn/ has a row") {
  std::vector<Op> covered;
  for (const NnRow& row : nn_rows()) covered.push_back(row.op);
  check_every_op_has_a_row(OpLayer::nn, covered);
}

}  // namespace qloss::test
