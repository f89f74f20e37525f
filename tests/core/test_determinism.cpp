// test_determinism.cpp: the same graph at 1 and at 2 OpenMP threads gives bitwise identical
// outputs and gradients. Sizes are chosen to span many chunks and GEMM tiles.
#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/rng.h"

namespace qloss::test {

struct RunResult {
  std::vector<float> out, ga, gb;
};

static Tensor random_tensor(const Shape& s, Rng& rng) {
  std::vector<float> v(size_t(s.numel()));
  for (float& x : v) x = rng.normal();
  return Tensor::from(s, std::move(v), true);
}

static RunResult run_graph(int threads) {
  set_num_threads(threads);
  Rng rng(42, 0);
  Tensor a = random_tensor({3, 150, 70}, rng), b = random_tensor({70, 700}, rng);
  Tensor h = leaky_relu(matmul(a, b), 0.2f);                  // (3, 150, 700): many tiles
  Tensor m = max(h, 2, true).values;                           // (3, 150, 1)
  Tensor s = sum(mul(sub(h, m), h), 1);                        // broadcast backward over 700
  std::vector<int64_t> idx;
  for (int64_t i = 0; i < 2000; ++i) idx.push_back(int64_t(rng.below(700)));
  Tensor g = index_select(s, 1, idx);                          // repeated rows: scatter-add backward
  Tensor y = add(mean(tanh(g)), sum(square(b)));
  y.backward();
  return {y.values(), a.grad(), b.grad()};
}

TEST_CASE("determinism: 1 and 2 threads agree bit for bit") {
  const int before = num_threads();
  RunResult one = run_graph(1), two = run_graph(2), again = run_graph(2);
  set_num_threads(before);
  CHECK(one.out == two.out);
  CHECK(one.ga == two.ga);
  CHECK(one.gb == two.gb);
  CHECK(two.ga == again.ga);
}

// parallel_jobs: every job runs, each once, and the lowest failing job's exception comes out after
// the loop, at any thread count; inside a job a parallel_for runs on the job's thread alone.
TEST_CASE("parallel_jobs: all jobs run, the lowest job's exception is rethrown after the loop") {
  const int before = num_threads();
  for (const int threads : {1, 2}) {
    CAPTURE(threads);
    set_num_threads(threads);
    std::vector<int> ran(7, 0), inner(7, 0);
    try {
      parallel_jobs(7, [&](int64_t i) {
        ++ran[size_t(i)];
        inner[size_t(i)] = threads_here();
        if (i == 5 || i == 2) throw std::runtime_error("job " + std::to_string(i));
      });
      FAIL("no exception");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "job 2");
    }
    CHECK(ran == std::vector<int>(7, 1));
    CHECK(inner == std::vector<int>(7, 1));
  }
  set_num_threads(before);
}

}  // namespace qloss::test
