// test_parity.cpp: core ops against PyTorch 1.13 (fixture tests/fixtures/core_ops.safetensors).
// Tolerance: rtol 1e-6, atol 1e-7 — these ops copy or select values, so they must agree exactly up
// to the float32 rounding of the fixture's own products.
#include <doctest/doctest.h>

#include "core/ops.h"
#include "tests/fixture.h"

namespace qloss::test {

TEST_CASE("parity: max over an axis, values, argmax and gradient") {
  Fixture fx("core_ops.safetensors");
  Tensor x = fx.tensor("max.x", true);
  MaxResult r = max(x, 1);
  check_close(r.values, fx.tensor("max.y"), "max values", 0, 0);
  CHECK(r.indices.data == fx.indices("max.indices").data);
  r.values.backward(fx.tensor("max.R"));
  check_grad_close(x, fx.tensor("max.grad_x"), "max grad", 0, 0);
}

TEST_CASE("parity: gather along axis 1 with repeated indices") {
  Fixture fx("core_ops.safetensors");
  Tensor x = fx.tensor("gather.x", true);
  Tensor y = gather(x, 1, fx.indices("gather.index"));
  check_close(y, fx.tensor("gather.y"), "gather", 0, 0);
  y.backward(fx.tensor("gather.R"));
  check_grad_close(x, fx.tensor("gather.grad_x"), "gather grad", 1e-6, 1e-7);
}

TEST_CASE("parity: leaky_relu with slope 0.2") {
  Fixture fx("core_ops.safetensors");
  Tensor x = fx.tensor("leaky_relu.x", true);
  Tensor y = leaky_relu(x, 0.2f);
  check_close(y, fx.tensor("leaky_relu.y"), "leaky_relu", 1e-6, 1e-7);
  y.backward(fx.tensor("leaky_relu.R"));
  check_grad_close(x, fx.tensor("leaky_relu.grad_x"), "leaky_relu grad", 1e-6, 1e-7);
}

}  // namespace qloss::test
