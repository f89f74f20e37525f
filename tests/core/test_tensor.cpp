// test_tensor.cpp: tensor basics, the tape, broadcasting values, and errors at graph-build time.
#include <doctest/doctest.h>

#include <algorithm>

#include "core/autograd.h"
#include "core/fast/wave_sweep.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/rng.h"

namespace qloss::test {

static std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_CASE("tensor: shapes, values and broadcasting") {
  Tensor a = Tensor::from({2, 3}, {1, 2, 3, 4, 5, 6});
  Tensor b = Tensor::from({3}, {10, 20, 30});
  Tensor c = add(a, b);
  CHECK(c.shape() == Shape{2, 3});
  CHECK(c.values() == std::vector<float>{11, 22, 33, 14, 25, 36});
  Tensor col = Tensor::from({2, 1}, {100, 200});
  CHECK(mul(a, col).values() == std::vector<float>{100, 200, 300, 800, 1000, 1200});
  CHECK(sum(a, 0).values() == std::vector<float>{5, 7, 9});
  CHECK(transpose(a, 0, 1).values() == std::vector<float>{1, 4, 2, 5, 3, 6});
  CHECK(Shape{2, 3}.str() == "[2, 3]");
  CHECK(Shape{}.str() == "[]");
}

TEST_CASE("tensor: max breaks ties towards the lowest index") {
  MaxResult r = max(Tensor::from({2, 4}, {1, 3, 3, 0, 2, 2, 2, 2}), 1);
  CHECK(r.indices.data == std::vector<int64_t>{1, 0});
  CHECK(r.values.values() == std::vector<float>{3, 2});
}

TEST_CASE("tensor: a shape mismatch names both shapes") {
  Tensor a = Tensor::zeros({2, 3}), b = Tensor::zeros({4, 3});
  CHECK(error_of([&] { add(a, b); }) == "add: shapes [2, 3] and [4, 3] cannot be broadcast together");
  CHECK(error_of([&] { matmul(a, b); }).find("[2, 3] and [4, 3]") != std::string::npos);
  CHECK(error_of([&] { concat({a, Tensor::zeros({2, 3, 1})}, 0); }).find("[2, 3] and [2, 3, 1]") != std::string::npos);
  CHECK(error_of([&] { reshape(a, {4, 2}); }).find("[2, 3]") != std::string::npos);
  CHECK(error_of([&] { index_select(a, 0, {2}); }).find("out of range") != std::string::npos);
  CHECK(error_of([&] { gather(a, 1, Indices{{2, 1}, {0, 3}}); }).find("out of range") != std::string::npos);
}

TEST_CASE("tensor: backward from a non-scalar needs a gradient") {
  Tensor a = Tensor::zeros({2, 3}, true);
  Tensor y = mul_scalar(a, 2.0f);
  CHECK(error_of([&] { y.backward(); }).find("one-element tensor, got shape [2, 3]") != std::string::npos);
  CHECK(error_of([&] { y.backward(Tensor::zeros({3})); }).find("grad_output has shape [3]") != std::string::npos);
  CHECK(error_of([&] { Tensor::zeros({1}).backward(); }).find("does not require grad") != std::string::npos);
}

TEST_CASE("tensor: gradients accumulate into leaves and the graph is freed") {
  Tensor x = Tensor::from({3}, {1, 2, 3}, true);
  Tensor y = sum(square(x));
  CHECK_FALSE(y.is_leaf());
  y.backward();
  CHECK(x.grad() == std::vector<float>{2, 4, 6});
  CHECK(y.is_leaf());  // its node was released by the sweep
  sum(x).backward();
  CHECK(x.grad() == std::vector<float>{3, 5, 7});
  x.zero_grad();
  CHECK_FALSE(x.has_grad());
}

TEST_CASE("tensor: backward with a leaf hook hands over each leaf once, its gradient complete") {
  auto build = [](const Tensor& a, const Tensor& b, const Tensor& c) {
    const Tensor h = mul(a, b);                       // a and b used once
    return sum(add(mul(h, c), mul(c, c)));            // c used twice, by nodes far apart
  };
  Tensor a = Tensor::from({3}, {1, 2, 3}, true), b = Tensor::from({3}, {4, 5, 6}, true), c = Tensor::from({3}, {7, 8, 9}, true);
  build(a, b, c).backward();
  const std::vector<float> ga = a.grad(), gb = b.grad(), gc = c.grad();
  a.zero_grad(), b.zero_grad(), c.zero_grad();
  const Tensor unused = Tensor::from({1}, {0}, true);
  std::vector<std::pair<TensorImpl*, std::vector<float>>> seen;
  backward(build(a, b, c), [&](TensorImpl& leaf) { seen.push_back({&leaf, leaf.grad}); });
  REQUIRE(seen.size() == 3);
  for (auto& [leaf, grad] : seen) {
    CHECK(std::count_if(seen.begin(), seen.end(), [&](const auto& s) { return s.first == leaf; }) == 1);
    CHECK(grad == (leaf == a.impl() ? ga : leaf == b.impl() ? gb : gc));
  }
  CHECK_THROWS_WITH(backward(unused, [](TensorImpl&) {}), doctest::Contains("one-element result"));
}

// Groups (NodeGroup) whose backwards may run at once, one per thread: five "patches", each its own
// weight and its own copy of a shared input, as the decoder builds them. The sweep pairs them up at
// 2 threads; the gradients and the order in which leaves reach the hook are those of 1 thread.
struct GroupedRun {
  std::vector<std::vector<float>> grads;  // x's, then each group's weight's
  std::vector<int> hooked;                // leaves in the order the hook got them: x 0, weights 1..5, w 6
  std::vector<std::vector<int>> waves;    // backward_waves at 2 threads
};

// shared_weight: every group's first op also multiplies by one more leaf w, so that any two groups
// write w's gradient (a wave may start inside a group, once its nodes that conflict have run: here
// the last to run); chained: group g also takes group g − 1's output, so each waits for the next.
static GroupedRun grouped_run(int threads, bool shared_weight, bool chained) {
  const int before = num_threads();
  set_num_threads(threads);
  const int64_t n = 3000;  // several parallel chunks per op
  Rng rng(5, 0);
  auto values = [&] {
    std::vector<float> v(static_cast<size_t>(n));
    for (float& x : v) x = rng.normal();
    return v;
  };
  Tensor x = Tensor::from({n}, values(), true), w = Tensor::from({n}, values(), true);
  std::vector<Tensor> weights, outs;
  for (int g = 0; g < 5; ++g) {
    weights.push_back(Tensor::from({n}, values(), true));
    Tensor xg = reshape(x, {n});  // a copy per group, outside the group
    if (chained && g > 0) xg = add(xg, outs.back());
    NodeGroup group(g);
    if (shared_weight) xg = mul(xg, w);  // the group's first op: its backward runs last
    Tensor h = tanh(mul(xg, weights.back()));
    outs.push_back(mul(h, mul_scalar(h, 0.5f)));
  }
  Tensor loss = sum(concat(outs, 0));
  GroupedRun r;
  r.waves = backward_waves(loss, 2);
  std::vector<TensorImpl*> leaves{x.impl()};
  for (const Tensor& wg : weights) leaves.push_back(wg.impl());
  leaves.push_back(w.impl());
  backward(loss, [&](TensorImpl& leaf) {
    r.hooked.push_back(int(std::find(leaves.begin(), leaves.end(), &leaf) - leaves.begin()));
  });
  r.grads.push_back(x.grad());
  for (const Tensor& wg : weights) r.grads.push_back(wg.grad());
  if (shared_weight) r.grads.push_back(w.grad());
  set_num_threads(before);
  return r;
}

TEST_CASE("tensor: node groups run their backwards at once with the plain sweep's bits and hook order") {
  const GroupedRun one = grouped_run(1, false, false), two = grouped_run(2, false, false);
  CHECK(two.waves == std::vector<std::vector<int>>{{4, 3}, {2, 1}});  // group 0 alone runs as usual
  CHECK(one.grads == two.grads);
  CHECK(one.hooked == two.hooked);
  CHECK(one.hooked.size() == 6);
}

TEST_CASE("tensor: groups that share a gradient buffer or need each other's gradient never run at once") {
  const GroupedRun shared1 = grouped_run(1, true, false), shared2 = grouped_run(2, true, false);
  CHECK(shared2.waves.empty());  // every pair writes w's gradient
  CHECK(shared1.grads == shared2.grads);
  const GroupedRun chained1 = grouped_run(1, false, true), chained2 = grouped_run(2, false, true);
  CHECK(chained2.waves.empty());  // group g − 1's output feeds group g
  CHECK(chained1.grads == chained2.grads);
  CHECK(chained1.hooked == chained2.hooked);
}

TEST_CASE("tensor: no-grad scope and detach record nothing") {
  Tensor x = Tensor::from({2}, {1, 2}, true);
  {
    NoGradGuard guard;
    Tensor y = mul(x, x);
    CHECK_FALSE(y.requires_grad());
    CHECK(y.is_leaf());
  }
  Tensor d = detach(mul(x, x));
  CHECK_FALSE(d.requires_grad());
  Tensor z = sum(mul(d, x));  // gradient flows through x only, d is a constant
  z.backward();
  CHECK(x.grad() == std::vector<float>{1, 4});
}

TEST_CASE("tensor: a long chain does not overflow the stack") {
  Tensor x = Tensor::from({1}, {1}, true);
  Tensor y = x;
  for (int i = 0; i < 100000; ++i) y = mul_scalar(y, 1.0f);
  sum(y).backward();
  CHECK(x.grad()[0] == 1.0f);
}

}  // namespace qloss::test
