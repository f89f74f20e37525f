// test_determinism.cpp: the same graph at 1 and at 2 OpenMP threads gives bitwise identical
// outputs and gradients. Sizes are chosen to span many chunks and GEMM tiles. And the tree's
// shards (core/tree_sum.h, the ranks of a data-parallel run): their partials, added in the tree's
// order, give the whole batch's tree sum bit for bit, at any count of shapes and of parts.
#include <doctest/doctest.h>

#include <stdexcept>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "core/autograd.h"
#include "core/batch_comm.h"
#include "core/ops.h"
#include "core/fast/parallel_jobs.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "core/tree_sum.h"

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
  Tensor y = add(mul_scalar(sum(tanh(g)), 1.0f / float(g.numel())), sum(square(b)));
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

// Values whose float sum depends on the order of the additions (magnitudes 2^-20 to 2^20).
TEST_CASE("tree_sum_shards: any count over any number of parts gives tree_sum's bits") {
  Rng rng(3, 0);
  const int64_t width = 5;
  for (int64_t count = 1; count <= 40; ++count) {
    std::vector<float> shapes(size_t(count * width));
    for (float& x : shapes) x = std::ldexp(rng.normal(), int(rng.below(41)) - 20);
    std::vector<float> whole = shapes;
    tree_sum(whole.data(), count, width);
    for (int parts = 1; parts <= 9; ++parts) {
      CAPTURE(count);
      CAPTURE(parts);
      const std::vector<int64_t> bounds = tree_shards(count, parts);
      REQUIRE(bounds.size() == size_t(parts) + 1);
      CHECK(bounds.front() == 0);
      CHECK(bounds.back() == count);
      int64_t least = count, most = 0;
      std::vector<float> partials(size_t(parts * width), 1e30f);  // an empty shard's row: not read
      for (int r = 0; r < parts; ++r) {
        const int64_t lo = bounds[size_t(r)], hi = bounds[size_t(r) + 1];
        CHECK(lo <= hi);
        CHECK((lo < hi) == (r < count));  // empty shards only past `count` parts
        least = std::min(least, hi - lo);
        most = std::max(most, hi - lo);
        if (lo == hi) continue;
        std::vector<float> mine(shapes.begin() + lo * width, shapes.begin() + hi * width);
        tree_sum(mine.data(), hi - lo, width);  // the shard's own tree, as a rank sums it
        std::copy(mine.begin(), mine.begin() + width, partials.begin() + r * width);
      }
      if (parts <= count) CHECK(most * parts < 2 * count);  // the largest under twice an even share
      if (count % parts == 0 && (parts & (parts - 1)) == 0) CHECK(least == most);  // a power of two dividing
      tree_sum_shards(partials.data(), bounds, width, width);
      CHECK(std::memcmp(partials.data(), whole.data(), sizeof(float) * size_t(width)) == 0);
    }
  }
  std::vector<float> ranks = {1e8f, 1.0f, -1e8f, 1.0f};  // bounds 0, 1, ..., R: tree_sum over R rows
  tree_sum_shards(ranks.data(), {0, 1, 2, 3, 4}, 1, 1);
  CHECK(ranks[0] == (1e8f + 1.0f) + (-1e8f + 1.0f));
}

}  // namespace qloss::test
