// gradcheck.h: finite-difference gradient check shared by every suite (core ops, nn layers, losses).
//
// For y = f(inputs) and a fixed random R of y's shape, L = sum(y * R) accumulated in double. The
// analytic gradient comes from backward(); the numeric one from central differences
// (L(x + eps) - L(x - eps)) / (2 eps) per input element, under NoGradGuard. Given the Op a check is
// about (core/op_list.h), the graph of y must hold a node of that op: a gradcheck table row cannot
// check some other op by mistake.
#pragma once
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/rng.h"

namespace qloss::test {

using OpFn = std::function<Tensor(const std::vector<Tensor>&)>;

// How to draw an input's values so the check is away from kinks, ties and poles.
enum class Domain {
  Any,        // uniform in [-1, 1]
  Positive,   // uniform in [0.5, 2]
  AwayZero,   // |x| in [0.1, 1] with a random sign (relu, leaky_relu)
  Distinct,   // a shuffled grid with gaps of 0.05: no two values within 2 eps (max)
};

inline Tensor random_input(const Shape& shape, Domain d, Rng& rng) {
  const int64_t n = shape.numel();
  std::vector<float> v(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const float u = rng.uniform();
    switch (d) {
      case Domain::Any: v[size_t(i)] = 2.0f * u - 1.0f; break;
      case Domain::Positive: v[size_t(i)] = 0.5f + 1.5f * u; break;
      case Domain::AwayZero: v[size_t(i)] = (rng.below(2) ? 1.0f : -1.0f) * (0.1f + 0.9f * u); break;
      case Domain::Distinct: v[size_t(i)] = 0.05f * float(i) - 0.025f * float(n); break;
    }
  }
  if (d == Domain::Distinct)
    for (int64_t i = n - 1; i > 0; --i) std::swap(v[size_t(i)], v[size_t(rng.below(uint32_t(i + 1)))]);
  return Tensor::from(shape, std::move(v), true);
}

inline double weighted_sum(const Tensor& y, const std::vector<float>& R) {
  double acc = 0.0;
  for (int64_t i = 0; i < y.numel(); ++i) acc += double(y.data()[i]) * R[size_t(i)];
  return acc;
}

// Whether the graph that produced y holds a node recorded as `op`.
inline bool graph_has_op(const Tensor& y, Op op) {
  std::vector<const TensorImpl*> todo{y.impl()};
  std::unordered_set<const TensorImpl*> seen;
  while (!todo.empty()) {
    const TensorImpl* t = todo.back();
    todo.pop_back();
    if (!t->node || !seen.insert(t).second) continue;
    if (t->node->op == op) return true;
    for (const auto& in : t->node->inputs) todo.push_back(in.get());
  }
  return false;
}

// The rows of one layer's gradcheck table name these ops; every op of `layer` must be among them.
inline void check_every_op_has_a_row(OpLayer layer, const std::vector<Op>& covered) {
  for (int i = 0; i < kOpCount; ++i) {
    const Op op = Op(i);
    if (op_layer(op) != layer) continue;
    bool found = false;
    for (Op c : covered) found = found || c == op;
    CHECK_MESSAGE(found, "op '", std::string(op_name(op)), "' has no gradcheck row");
  }
}

struct GradError {
  double worst = 0.0;  // largest |numeric - analytic| / (atol + rtol |analytic|): > 1 fails
  size_t input = 0;
  int64_t element = 0;
  double numeric = 0.0, analytic = 0.0;
};

// Compares analytic and numeric gradients of every input that requires grad.
// With `op`, the graph of y must hold that op.
inline GradError gradcheck_error(const OpFn& f, std::vector<Tensor> inputs, uint64_t seed, float eps = 1e-2f,
                                 double atol = 2e-3, double rtol = 1e-2, std::optional<Op> op = std::nullopt) {
  Rng rng(seed, 7);
  for (Tensor& t : inputs) t.zero_grad();
  Tensor y = f(inputs);
  if (op) REQUIRE_MESSAGE(graph_has_op(y, *op), "the checked function does not record op '", std::string(op_name(*op)), "'");
  std::vector<float> R(size_t(y.numel()));
  for (float& r : R) r = rng.normal();
  y.backward(Tensor::from(y.shape(), R));
  GradError e;
  NoGradGuard no_grad;
  for (size_t k = 0; k < inputs.size(); ++k) {
    Tensor& x = inputs[k];
    if (!x.requires_grad()) continue;
    REQUIRE_MESSAGE(x.has_grad(), "input ", k, " received no gradient");
    for (int64_t i = 0; i < x.numel(); ++i) {
      const float keep = x.data()[i];
      x.data()[i] = keep + eps;
      const double up = weighted_sum(f(inputs), R);
      x.data()[i] = keep - eps;
      const double down = weighted_sum(f(inputs), R);
      x.data()[i] = keep;
      const double numeric = (up - down) / (2.0 * double(eps)), analytic = x.grad()[size_t(i)];
      const double err = std::abs(numeric - analytic) / (atol + rtol * std::abs(analytic));
      if (err > e.worst) e = {err, k, i, numeric, analytic};
    }
  }
  return e;
}

// gradcheck_error() that fails the current test case with the worst element named.
inline void gradcheck(const OpFn& f, std::vector<Tensor> inputs, uint64_t seed, float eps = 1e-2f,
                      double atol = 2e-3, double rtol = 1e-2, std::optional<Op> op = std::nullopt) {
  const GradError e = gradcheck_error(f, std::move(inputs), seed, eps, atol, rtol, op);
  CHECK_MESSAGE(e.worst <= 1.0, "input ", e.input, " element ", e.element, ": numeric ", e.numeric, " analytic ",
                e.analytic);
}

}  // namespace qloss::test
