// test_gradcheck.cpp: one table, one row per differentiable op of core/ (ggml's test-backend-ops
// style). Every row of core/README.md's derivatives table names the row here that checks it.
#include <doctest/doctest.h>

#include "core/ops.h"
#include "tests/core/gradcheck.h"

namespace qloss::test {

struct GradRow {
  Op op;  // the op the row checks (its graph must hold it)
  const char* name;
  std::vector<Shape> shapes;
  std::vector<Domain> domains;  // one per input
  OpFn f;
  float eps = 1e-2f;
};

static const std::vector<GradRow>& rows() {
  using V = const std::vector<Tensor>&;
  const Domain A = Domain::Any, Z = Domain::AwayZero, D = Domain::Distinct;
  static const std::vector<GradRow> table = {
      {Op::add, "add", {{2, 3}, {2, 3}}, {A, A}, [](V x) { return add(x[0], x[1]); }},
      {Op::add, "add_broadcast", {{2, 3, 4}, {3, 1}}, {A, A}, [](V x) { return add(x[0], x[1]); }},
      {Op::add, "add_scalar_tensor", {{2, 3}, {}}, {A, A}, [](V x) { return add(x[0], x[1]); }},
      {Op::sub, "sub_broadcast", {{4}, {2, 3, 4}}, {A, A}, [](V x) { return sub(x[0], x[1]); }},
      {Op::mul, "mul", {{3, 5}, {3, 5}}, {A, A}, [](V x) { return mul(x[0], x[1]); }},
      {Op::mul, "mul_broadcast", {{2, 1, 4}, {3, 1}}, {A, A}, [](V x) { return mul(x[0], x[1]); }},
      {Op::mul_scalar, "mul_scalar", {{2, 5}}, {A}, [](V x) { return mul_scalar(x[0], -1.3f); }},
      {Op::relu, "relu", {{4, 5}}, {Z}, [](V x) { return relu(x[0]); }},
      {Op::leaky_relu, "leaky_relu", {{4, 5}}, {Z}, [](V x) { return leaky_relu(x[0], 0.2f); }},
      {Op::tanh, "tanh", {{4, 5}}, {A}, [](V x) { return tanh(x[0]); }},
      {Op::square, "square", {{4, 5}}, {A}, [](V x) { return square(x[0]); }},
      {Op::abs, "abs", {{4, 5}}, {Z}, [](V x) { return abs(x[0]); }},
      {Op::matmul, "matmul", {{3, 4}, {4, 5}}, {A, A}, [](V x) { return matmul(x[0], x[1]); }},
      {Op::matmul, "matmul_batched", {{2, 3, 4}, {2, 4, 5}}, {A, A}, [](V x) { return matmul(x[0], x[1]); }},
      {Op::matmul, "matmul_shared_left", {{3, 4}, {2, 4, 5}}, {A, A}, [](V x) { return matmul(x[0], x[1]); }},
      {Op::matmul, "matmul_shared_right", {{2, 3, 4}, {4, 5}}, {A, A}, [](V x) { return matmul(x[0], x[1]); }},
      {Op::sum, "sum", {{3, 4, 2}}, {A}, [](V x) { return sum(x[0]); }},
      {Op::sum, "sum_axis", {{3, 4, 2}}, {A}, [](V x) { return sum(x[0], 1); }},
      {Op::sum, "sum_axis_keepdim", {{3, 4, 2}}, {A}, [](V x) { return sum(x[0], -1, true); }},
      {Op::batch_mean, "batch_mean", {{3, 4, 2}}, {A}, [](V x) { return batch_mean(x[0], 1.0); }},
      {Op::batch_mean, "batch_mean_per_point", {{5, 7}}, {A}, [](V x) { return batch_mean(x[0], 7.0); }},
      {Op::max, "max_axis", {{3, 5, 4}}, {D}, [](V x) { return max(x[0], 1).values; }, 1e-2f},
      {Op::max, "max_last_keepdim", {{2, 3, 6}}, {D}, [](V x) { return max(x[0], -1, true).values; }, 1e-2f},
      {Op::reshape, "reshape", {{2, 6}}, {A}, [](V x) { return reshape(x[0], {3, -1}); }},
      {Op::permute, "permute", {{2, 3, 4, 2}}, {A}, [](V x) { return permute(x[0], {2, 0, 3, 1}); }},
      {Op::permute, "transpose", {{2, 3, 4}}, {A}, [](V x) { return transpose(x[0], 1, 2); }},
      {Op::concat, "concat", {{2, 1, 3}, {2, 4, 3}, {2, 2, 3}}, {A, A, A}, [](V x) { return concat({x[0], x[1], x[2]}, 1); }},
      {Op::index_select, "index_select", {{5, 3}}, {A}, [](V x) { return index_select(x[0], 0, {4, 0, 4, 2, 4}); }},
      {Op::index_select, "index_select_middle", {{2, 4, 3}}, {A}, [](V x) { return index_select(x[0], 1, {3, 3, 1}); }},
      {Op::gather, "gather", {{2, 4, 3}}, {A},
       [](V x) { return gather(x[0], 1, Indices{{2, 5, 2}, {0, 3, 1, 1, 3, 0, 2, 2, 3, 3, 1, 0, 0, 0, 2, 3, 1, 2, 3, 3}}); }},
      {Op::matmul, "composite_chain", {{2, 3}, {3, 4}}, {A, A},
       [](V x) { return sum(tanh(matmul(x[0], x[1])), 0); }},
      {Op::mul, "composite_reuse", {{3, 3}}, {A}, [](V x) { return mul(x[0], add(x[0], square(x[0]))); }},
  };
  return table;
}

TEST_CASE("gradcheck: every op of core/") {
  uint64_t seed = 1;
  for (const GradRow& row : rows()) {
    SUBCASE(row.name) {
      Rng rng(seed, 3);
      std::vector<Tensor> inputs;
      for (size_t i = 0; i < row.shapes.size(); ++i) inputs.push_back(random_input(row.shapes[i], row.domains[i], rng));
      gradcheck(row.f, inputs, seed, row.eps, 2e-3, 1e-2, row.op);
    }
    ++seed;
  }
}

TEST_CASE("gradcheck: every op of core/ has a row") {
  std::vector<Op> covered;
  for (const GradRow& row : rows()) covered.push_back(row.op);
  check_every_op_has_a_row(OpLayer::core, covered);
}

// The check itself must be able to fail: a deliberately wrong gradient is caught.
TEST_CASE("gradcheck: a wrong gradient is detected") {
  auto wrong = [](const std::vector<Tensor>& x) {
    Tensor y = empty_like_shape(x[0].shape());
    for (int64_t i = 0; i < y.numel(); ++i) y.data()[i] = x[0].data()[i] * x[0].data()[i];
    Tensor in = x[0];
    record(y, Op::square, {in}, [in](TensorImpl& out) {
      float* g = grad_or_null(in);
      for (size_t i = 0; i < out.grad.size(); ++i) g[i] += out.grad[i] * in.data()[i];  // should be 2x
    });
    return y;
  };
  Rng rng(5, 5);
  const GradError e = gradcheck_error(wrong, {random_input({3, 3}, Domain::Positive, rng)}, 5);
  CHECK(e.worst > 10.0);
}

// A row that names one op but checks another is caught.
TEST_CASE("gradcheck: a row must record the op it names") {
  Rng rng(6, 6);
  const Tensor x = random_input({2, 3}, Domain::Any, rng);
  CHECK(graph_has_op(tanh(square(x)), Op::square));
  CHECK_FALSE(graph_has_op(tanh(square(x)), Op::abs));
  CHECK_FALSE(graph_has_op(Tensor::zeros({2}), Op::square));
}

}  // namespace qloss::test
