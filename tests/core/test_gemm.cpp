// test_gemm.cpp: the fast kernel (gemm_fast) against the plain loops (gemm_plain, core/gemm.h),
// bit for bit, over odd shapes, both transposes, leading dimensions, batches (strided, shared,
// summed), accumulate on and off, at 1 and 2 threads — and the two thread counts give the same
// bits.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "core/gemm.h"
#include "core/kernels.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "core/tree_sum.h"

namespace qloss::test {

static std::vector<float> uniform_values(int64_t n, Rng& rng) {
  std::vector<float> v(static_cast<size_t>(n));
  for (float& x : v) x = rng.uniform(-1.0f, 1.0f);
  return v;
}

// Elements one operand of g spans: rows x (leading dimension) per batch, batches at `stride` apart.
static int64_t extent(int64_t rows, int64_t cols, int64_t ld, int64_t batches, int64_t stride) {
  return (batches - 1) * stride + (rows - 1) * (ld ? ld : cols) + cols;
}

// Runs g with kernel and reference on the same random operands (and the same initial C), and
// returns the kernel's C after checking it against the reference's within K-scaled rounding.
static std::vector<float> check_against_reference(const Gemm& g, uint64_t seed) {
  CAPTURE(g.M);
  CAPTURE(g.N);
  CAPTURE(g.K);
  CAPTURE(g.trans_a);
  CAPTURE(g.trans_b);
  CAPTURE(g.batches);
  CAPTURE(g.sum_batches);
  CAPTURE(g.accumulate);
  Rng rng(seed, 11);
  const int64_t ra = g.trans_a ? g.K : g.M, ca = g.trans_a ? g.M : g.K, rb = g.trans_b ? g.N : g.K,
                cb = g.trans_b ? g.K : g.N;
  const std::vector<float> A = uniform_values(extent(ra, ca, g.lda, g.batches, g.stride_a), rng),
                           B = uniform_values(extent(rb, cb, g.ldb, g.batches, g.stride_b), rng);
  const int64_t cbatches = g.sum_batches ? 1 : g.batches;
  const std::vector<float> C0 = uniform_values(extent(g.M, g.N, g.ldc, cbatches, g.stride_c), rng);
  std::vector<float> fast = C0, slow = C0;
  g.run(A.data(), B.data(), fast.data());
  {
    KernelsScope plain(Kernels::plain);
    g.run(A.data(), B.data(), slow.data());  // gemm_plain, the plain tier's loops
  }
  size_t differ = 0;  // the fast kernel gives the plain loops' bits
  for (size_t i = 0; i < fast.size(); ++i) differ += fast[i] != slow[i];
  CHECK(differ == 0);
  return fast;
}

static std::vector<Gemm> cases() {
  std::vector<Gemm> out;
  for (const int64_t M : {1, 7, 130})
    for (const int64_t N : {1, 17, 300})
      for (const int64_t K : {1, 5, 33})
        for (const bool ta : {false, true})
          for (const bool tb : {false, true}) out.push_back({.trans_a = ta, .trans_b = tb, .M = M, .N = N, .K = K});
  // Accumulate off: C's old values are ignored.
  out.push_back({.trans_b = true, .M = 129, .N = 257, .K = 9, .accumulate = false});
  // K over several of the kernel's blocks of k (256), with a remainder, and every transpose.
  for (const bool ta : {false, true})
    for (const bool tb : {false, true}) out.push_back({.trans_a = ta, .trans_b = tb, .M = 29, .N = 45, .K = 600});
  // Leading dimensions: blocks of wider matrices, used in place (patch_input's W + 2).
  out.push_back({.M = 6, .N = 5, .K = 4, .lda = 7, .ldb = 9, .ldc = 8});
  out.push_back({.trans_a = true, .trans_b = true, .M = 3, .N = 11, .K = 6, .lda = 5, .ldb = 10, .ldc = 12});
  // Batches: strided, a shared operand (stride 0), and summed into one C.
  out.push_back({.M = 9, .N = 13, .K = 7, .batches = 3, .stride_a = 63, .stride_b = 91, .stride_c = 117});
  out.push_back({.M = 9, .N = 13, .K = 7, .batches = 4, .stride_a = 0, .stride_b = 91, .stride_c = 117,
                 .accumulate = false});
  out.push_back({.trans_b = true, .M = 5, .N = 6, .K = 300, .batches = 3, .stride_a = 1500, .stride_b = 1800,
                 .sum_batches = true});
  out.push_back({.trans_a = true, .M = 140, .N = 270, .K = 3, .batches = 2, .stride_a = 420, .stride_b = 810,
                 .sum_batches = true, .accumulate = false});
  return out;
}

TEST_CASE("gemm: the fast kernel gives the plain loops' bits, at 1 and 2 threads") {
  const int before = num_threads();
  uint64_t seed = 1;
  for (const Gemm& g : cases()) {
    set_num_threads(1);
    const std::vector<float> one = check_against_reference(g, seed);
    set_num_threads(2);
    const std::vector<float> two = check_against_reference(g, seed);
    CHECK(one == two);
    ++seed;
  }
  set_num_threads(before);
}

// Element (i, j) as gemm.h defines it: one fma chain over k in order, from C's old value when
// accumulating, else from 0.
static float fma_chain(const Gemm& g, const float* A, const float* B, float c_old, int64_t i, int64_t j) {
  const int64_t la = g.lda ? g.lda : (g.trans_a ? g.M : g.K), lb = g.ldb ? g.ldb : (g.trans_b ? g.K : g.N);
  float c = g.accumulate ? c_old : 0.0f;
  for (int64_t k = 0; k < g.K; ++k)
    c = std::fma(g.trans_a ? A[k * la + i] : A[i * la + k], g.trans_b ? B[j * lb + k] : B[k * lb + j], c);
  return c;
}

TEST_CASE("gemm: each element is the fma chain over k in order, whatever its place: a block alone gives its bits") {
  // 150 x 300 spans 2 x 2 tiles and partial register blocks; K = 600 three blocks of k. Every
  // element equals the chain computed alone, so rows or columns taken as their own product give
  // the same bits as in the whole product (what lets one product span a batch's shapes).
  const int64_t M = 150, N = 300, K = 600;
  Rng rng(9, 1);
  for (const bool ta : {false, true})
    for (const bool tb : {false, true})
      for (const bool acc : {false, true}) {
        CAPTURE(ta);
        CAPTURE(tb);
        CAPTURE(acc);
        const std::vector<float> A = uniform_values(M * K, rng), B = uniform_values(K * N, rng),
                                 C0 = uniform_values(M * N, rng);
        const Gemm g{.trans_a = ta, .trans_b = tb, .M = M, .N = N, .K = K, .accumulate = acc};
        std::vector<float> whole = C0;
        g.run(A.data(), B.data(), whole.data());
        int64_t wrong = 0;
        for (int64_t i = 0; i < M; ++i)
          for (int64_t j = 0; j < N; ++j)
            wrong += whole[size_t(i * N + j)] != fma_chain(g, A.data(), B.data(), C0[size_t(i * N + j)], i, j);
        CHECK(wrong == 0);
        // Rows [37, 50) and columns [101, 140) as a product of their own, in place through the
        // leading dimensions.
        const int64_t r0 = 37, rows = 13, c0 = 101, cols = 39;
        Gemm part = g;
        part.M = rows, part.N = cols, part.lda = ta ? M : K, part.ldb = tb ? K : N, part.ldc = N;
        std::vector<float> block = C0;
        part.run(A.data() + (ta ? r0 : r0 * K), B.data() + (tb ? c0 * K : c0), block.data() + r0 * N + c0);
        for (int64_t i = r0; i < r0 + rows; ++i)
          for (int64_t j = c0; j < c0 + cols; ++j) wrong += block[size_t(i * N + j)] != whole[size_t(i * N + j)];
        CHECK(wrong == 0);
      }
}

TEST_CASE("gemm: summed batches add in the tree, so a shard's sums combine to the whole batch's bits") {
  // The weight gradient of 8 shapes, dW = Σ_b g_b x_bᵀ, against two shards of 4 (and four of 2)
  // each summed alone and then added as core/tree_sum.h adds them: the same bits.
  const int64_t M = 150, N = 70, K = 40, B = 8;
  Rng rng(5, 3);
  const std::vector<float> A = uniform_values(B * M * K, rng), X = uniform_values(B * N * K, rng);
  auto dw = [&](int64_t first, int64_t count) {
    std::vector<float> c(size_t(M * N));
    Gemm{.trans_b = true, .M = M, .N = N, .K = K, .batches = count, .stride_a = M * K, .stride_b = N * K,
         .sum_batches = true, .accumulate = false}
        .run(A.data() + first * M * K, X.data() + first * N * K, c.data());
    return c;
  };
  const std::vector<float> whole = dw(0, B);
  for (const int64_t shards : {2, 4}) {
    CAPTURE(shards);
    std::vector<float> parts;
    for (int64_t r = 0; r < shards; ++r) {
      const std::vector<float> p = dw(r * B / shards, B / shards);
      parts.insert(parts.end(), p.begin(), p.end());
    }
    tree_sum(parts.data(), shards, M * N);
    CHECK(std::vector<float>(parts.begin(), parts.begin() + M * N) == whole);
  }
  // Not a running sum: summing the shards in a row differs somewhere (else the test could not fail).
  const std::vector<float> a = dw(0, 2), b = dw(2, 2), c = dw(4, 2), d = dw(6, 2);
  bool differs = false;
  for (size_t i = 0; i < size_t(M * N); ++i) differs |= ((a[i] + b[i]) + c[i]) + d[i] != whole[i];
  CHECK(differs);
}

TEST_CASE("gemm: a batch sum over few tiles, run as one job per tile and batch, gives the tile path's bits") {
  // 600 x 1040 is 5 x 5 = 25 tiles: each tile sums its batches itself. A block of 130 x 300 of it
  // as its own product is 2 x 2 tiles, under core/fast/gemm_kernel.cpp's kSpreadTiles: one job per (tile, batch),
  // then the tree in a second pass. Both must give the same bits, accumulating or not.
  const int64_t M = 600, N = 1040, K = 40, B = 5;
  const int before = num_threads();
  Rng rng(11, 2);
  const std::vector<float> A = uniform_values(B * M * K, rng), X = uniform_values(B * N * K, rng),
                           C0 = uniform_values(M * N, rng);
  for (const bool acc : {false, true}) {
    CAPTURE(acc);
    const Gemm g{.trans_b = true, .M = M, .N = N, .K = K, .batches = B, .stride_a = M * K, .stride_b = N * K,
                 .sum_batches = true, .accumulate = acc};
    std::vector<float> whole = C0;
    g.run(A.data(), X.data(), whole.data());
    const int64_t r0 = 200, rows = 130, c0 = 500, cols = 300;
    Gemm part = g;
    part.M = rows, part.N = cols, part.lda = K, part.ldb = K, part.ldc = N;
    for (const int threads : {1, 2}) {
      CAPTURE(threads);
      set_num_threads(threads);
      std::vector<float> block = C0;
      part.run(A.data() + r0 * K, X.data() + c0 * K, block.data() + r0 * N + c0);
      int64_t wrong = 0, touched = 0;
      for (int64_t i = 0; i < M; ++i)
        for (int64_t j = 0; j < N; ++j) {
          const bool inside = i >= r0 && i < r0 + rows && j >= c0 && j < c0 + cols;
          const size_t e = size_t(i * N + j);
          wrong += block[e] != (inside ? whole[e] : C0[e]);
          touched += inside && block[e] != C0[e];
        }
      CHECK(wrong == 0);
      CHECK(touched > rows * cols / 2);  // the block was written, not left as it was
    }
  }
  set_num_threads(before);
}

TEST_CASE("gemm: the plain loops are a product (2 x 2 by hand, every transpose, a batch sum)") {
  const float A[] = {1, 2, 3, 4}, B[] = {5, 6, 7, 8};
  float C[] = {1, 1, 1, 1};
  gemm_plain({.M = 2, .N = 2, .K = 2}, A, B, C);  // accumulate: C = 1 + A B
  CHECK(std::vector<float>(C, C + 4) == std::vector<float>{20, 23, 44, 51});
  gemm_plain({.trans_a = true, .M = 2, .N = 2, .K = 2, .accumulate = false}, A, B, C);  // Aᵀ B
  CHECK(std::vector<float>(C, C + 4) == std::vector<float>{26, 30, 38, 44});
  gemm_plain({.trans_b = true, .M = 2, .N = 2, .K = 2, .accumulate = false}, A, B, C);  // A Bᵀ
  CHECK(std::vector<float>(C, C + 4) == std::vector<float>{17, 23, 39, 53});
  // Two 1 x 2 by 2 x 2 batches summed: [1 2] B + [3 4] B = [4 6] B.
  gemm_plain({.M = 1, .N = 2, .K = 2, .batches = 2, .stride_a = 2, .sum_batches = true, .accumulate = false}, A, B, C);
  CHECK(std::vector<float>(C, C + 2) == std::vector<float>{62, 72});
}

}  // namespace qloss::test
