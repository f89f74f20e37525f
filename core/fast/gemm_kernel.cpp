// fast/gemm_kernel.cpp: the fast tier's matrix-product kernel, gemm_fast — tiles, packing, a
// register-blocked micro-kernel — for the product core/gemm.h defines:
//
//   C (+)= op(A) op(B),   c_ij ← fma(a_ik, b_kj, c_ij) for k = 0 .. K − 1 in order
//
// Its plain counterpart is gemm_plain (core/matmul.cpp: the same chains as loops); the two give the
// same bits, and tests/core/test_gemm.cpp holds them to it.
//
// gemm_fast cuts C into equal tiles of at most 128 x 256, fixed by the shape, one thread per tile.
// Inside a tile, every element of C is one chain of fused multiply-adds over k = 0, 1, ..., K − 1
// in order, starting from 0 (or from C's old value when accumulating): c ← fma(a_ik, b_kj, c). No
// step of that chain depends on where the element sits — its tile, its place in a register block,
// the block's size, the thread — so a product over some of the rows or columns gives the same bits
// as those rows or columns of the whole product, and the result does not depend on the thread
// count. (Eigen's kernel, used before, rounded a column by its place in the tile; the data-parallel
// identity of core/batch_comm.h then needed one product per shape.) fma is exactly rounded, so the
// vector kernels (AVX-512, AVX2) and the scalar one give the same bits too.
//
// With sum_batches, each tile holds every batch's product from zero and adds them in
// core/tree_sum.h's tree, so a run of batches the tree splits off sums to the same bits as that
// run alone (data-parallel shards). A batch sum over fewer than kSpreadTiles tiles instead runs
// one job per (tile, batch) and the tree in a second pass: the same bits, both threads busy.
//
// The kernel, in the usual BLIS shape: for each block of kKc values of k, the tile's rows of op(A)
// are packed kMr at a time (k-major: the kMr values of one k side by side), then for each panel of
// kNr columns of op(B) (packed k-major too, kNr values per k), the micro-kernel runs every row
// panel against it: kMr x kNr sums in registers, per k one broadcast of a_ik and kNr / lanes loads
// of b_kj. A partial panel is zero-padded in the packed copy and masked (or copied) at C, so the
// same instructions run for every element. Across k blocks the chain continues from C's stored
// float, which is exactly the register's value, so the blocking changes no bit either.
#include "core/gemm.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>
#if defined(__AVX__)
#include <immintrin.h>
#endif

#include "core/buffer.h"
#include "core/parallel.h"
#include "core/profile.h"
#include "core/tree_sum.h"

namespace qloss {

static constexpr int64_t kTileRows = 128, kTileCols = 256;
// A batch sum with fewer tiles than this runs each (tile, batch) product as its own job and adds
// them in a second pass (gemm_fast): a small weight gradient summed over many shapes (EdgeConv's
// 32 x 64 is one tile) would otherwise keep one thread busy and the rest waiting. A constant, not
// the thread count, so the jobs — and the bits, which are the same either way — never depend on it.
static constexpr int64_t kSpreadTiles = 16;

// The vector of the micro-kernel: kLanes floats with load, store, broadcast and fma. kMr x kNr is
// the register block: kMr rows of 2 vectors (AVX-512: 12 x 32, 24 of the 32 registers; AVX2:
// 6 x 16, 12 of 16; scalar: 4 x 8).
#if defined(__AVX512F__)
using Vec = __m512;
static constexpr int64_t kLanes = 16, kMr = 12;
static Vec vload(const float* p) { return _mm512_loadu_ps(p); }
static void vstore(float* p, Vec v) { _mm512_storeu_ps(p, v); }
static Vec vbroadcast(float x) { return _mm512_set1_ps(x); }
static Vec vzero() { return _mm512_setzero_ps(); }
static Vec vfma(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
#elif defined(__AVX2__) && defined(__FMA__)
using Vec = __m256;
static constexpr int64_t kLanes = 8, kMr = 6;
static Vec vload(const float* p) { return _mm256_loadu_ps(p); }
static void vstore(float* p, Vec v) { _mm256_storeu_ps(p, v); }
static Vec vbroadcast(float x) { return _mm256_set1_ps(x); }
static Vec vzero() { return _mm256_setzero_ps(); }
static Vec vfma(Vec a, Vec b, Vec c) { return _mm256_fmadd_ps(a, b, c); }
#else
struct Vec {
  float v[4];
};
static constexpr int64_t kLanes = 4, kMr = 4;
static Vec vload(const float* p) { Vec r; std::memcpy(r.v, p, sizeof r.v); return r; }
static void vstore(float* p, Vec v) { std::memcpy(p, v.v, sizeof v.v); }
static Vec vbroadcast(float x) { return Vec{{x, x, x, x}}; }
static Vec vzero() { return Vec{{0.0f, 0.0f, 0.0f, 0.0f}}; }
static Vec vfma(Vec a, Vec b, Vec c) {
  for (int l = 0; l < 4; ++l) c.v[l] = std::fma(a.v[l], b.v[l], c.v[l]);
  return c;
}
#endif
static constexpr int64_t kNr = 2 * kLanes, kKc = 256;

// One operand as op(X): the stored row-major X (leading dimension ld), transposed when t is set.
struct Operand {
  const float* x;
  int64_t ld;
  bool t;
};

#if defined(__AVX__)
// out[c ldo + r] = in[r ldi + c] for an 8 x 8 block (the usual unpack / shuffle / lane-permute).
static void transpose8(const float* in, int64_t ldi, float* out, int64_t ldo) {
  __m256 r[8], t[8];
  for (int i = 0; i < 8; ++i) r[i] = _mm256_loadu_ps(in + i * ldi);
  for (int i = 0; i < 8; i += 2) {
    t[i] = _mm256_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm256_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 8; i += 4) {
    r[i] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(1, 0, 1, 0));
    r[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(3, 2, 3, 2));
    r[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(1, 0, 1, 0));
    r[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  for (int i = 0; i < 4; ++i) {
    _mm256_storeu_ps(out + i * ldo, _mm256_permute2f128_ps(r[i], r[i + 4], 0x20));
    _mm256_storeu_ps(out + (i + 4) * ldo, _mm256_permute2f128_ps(r[i], r[i + 4], 0x31));
  }
}
#endif

// out[c ldo + r] = in[r ldi + c] for r < rows, c < cols: by 8 x 8 blocks where the machine has
// AVX, the rest one value at a time.
static void transpose_into(const float* in, int64_t ldi, int64_t rows, int64_t cols, float* out, int64_t ldo) {
  int64_t r = 0;
#if defined(__AVX__)
  for (; r + 8 <= rows; r += 8) {
    int64_t c = 0;
    for (; c + 8 <= cols; c += 8) transpose8(in + r * ldi + c, ldi, out + c * ldo + r, ldo);
    for (; c < cols; ++c)
      for (int64_t rr = r; rr < r + 8; ++rr) out[c * ldo + rr] = in[rr * ldi + c];
  }
#endif
  for (; r < rows; ++r)
    for (int64_t c = 0; c < cols; ++c) out[c * ldo + r] = in[r * ldi + c];
}

// Rows [i0, i0 + mr) of op(A) for k in [k0, k0 + kc), packed k-major: out[k kMr + i]. (Rows past
// mr are never read: micro_rows runs mr rows.)
static void pack_rows(const Operand& a, int64_t i0, int64_t mr, int64_t k0, int64_t kc, float* out) {
  if (!a.t) return transpose_into(a.x + i0 * a.ld + k0, a.ld, mr, kc, out, kMr);
  for (int64_t k = 0; k < kc; ++k) {  // op(A)'s row i is the stored column i: each k's values are contiguous
    const float* src = a.x + (k0 + k) * a.ld + i0;
    if (mr == kMr)
      std::memcpy(out + k * kMr, src, sizeof(float) * kMr);
    else
      for (int64_t i = 0; i < mr; ++i) out[k * kMr + i] = src[i];
  }
}

// Columns [j0, j0 + nr) of op(B) for k in [k0, k0 + kc), packed k-major: out[k kNr + j], columns
// past nr zero (the kernel computes them, and they are dropped).
static void pack_cols(const Operand& b, int64_t j0, int64_t nr, int64_t k0, int64_t kc, float* out) {
  if (!b.t) {  // each k's columns are contiguous in the stored row k
    for (int64_t k = 0; k < kc; ++k) {
      const float* src = b.x + (k0 + k) * b.ld + j0;
      float* dst = out + k * kNr;
      if (nr == kNr) {
        vstore(dst, vload(src));
        vstore(dst + kLanes, vload(src + kLanes));
        continue;
      }
      for (int64_t j = 0; j < kNr; ++j) dst[j] = j < nr ? src[j] : 0.0f;
    }
    return;
  }
  transpose_into(b.x + j0 * b.ld + k0, b.ld, nr, kc, out, kNr);  // op(B)'s column j is the stored row j
  if (nr < kNr)
    for (int64_t k = 0; k < kc; ++k)
      for (int64_t j = nr; j < kNr; ++j) out[k * kNr + j] = 0.0f;
}

// The R x kNr register block: c (ldc apart, nr ≤ kNr valid columns) ← its chain continued over
// kc values of k from the packed panels (from zero when !load). A partial block goes through a
// kNr-wide copy so that the same vector instructions run.
template <int R>
static void micro_kernel(int64_t kc, const float* ap, const float* bp, float* c, int64_t ldc, int64_t nr, bool load) {
  float edge[R * kNr];
  float* out = c;
  int64_t ld = ldc;
  if (nr < kNr) {  // stage a partial block in a full-width copy
    out = edge, ld = kNr;
    for (int i = 0; i < R; ++i) {
      if (load) std::memcpy(edge + i * kNr, c + i * ldc, size_t(nr) * sizeof(float));
      std::fill(edge + i * kNr + (load ? nr : 0), edge + (i + 1) * kNr, 0.0f);
    }
  }
  Vec acc[R][2];
#pragma GCC unroll 16
  for (int i = 0; i < R; ++i) {
    acc[i][0] = load ? vload(out + i * ld) : vzero();
    acc[i][1] = load ? vload(out + i * ld + kLanes) : vzero();
  }
  for (int64_t k = 0; k < kc; ++k) {
    const Vec b0 = vload(bp + k * kNr), b1 = vload(bp + k * kNr + kLanes);
#pragma GCC unroll 16
    for (int i = 0; i < R; ++i) {
      const Vec a = vbroadcast(ap[k * kMr + i]);
      acc[i][0] = vfma(a, b0, acc[i][0]);
      acc[i][1] = vfma(a, b1, acc[i][1]);
    }
  }
#pragma GCC unroll 16
  for (int i = 0; i < R; ++i) {
    vstore(out + i * ld, acc[i][0]);
    vstore(out + i * ld + kLanes, acc[i][1]);
  }
  if (nr < kNr)
    for (int i = 0; i < R; ++i) std::memcpy(c + i * ldc, edge + i * kNr, size_t(nr) * sizeof(float));
}

// The micro-kernel for mr ≤ kMr rows: one instantiation per row count, so each keeps its block in
// registers.
template <int R = kMr>
static void micro_rows(int64_t mr, int64_t kc, const float* ap, const float* bp, float* c, int64_t ldc, int64_t nr,
                       bool load) {
  if constexpr (R > 1)
    if (mr < R) return micro_rows<R - 1>(mr, kc, ap, bp, c, ldc, nr, load);
  micro_kernel<R>(kc, ap, bp, c, ldc, nr, load);
}

// The tile C[i0 .. i0 + mi, j0 .. j0 + nj] (+)= op(A) op(B) over K, c pointing at its first element.
static void tile_product(const Operand& a, const Operand& b, int64_t i0, int64_t j0, int64_t mi, int64_t nj, int64_t K,
                         bool accumulate, float* c, int64_t ldc) {
  if (K == 0) {
    if (!accumulate)
      for (int64_t i = 0; i < mi; ++i) std::fill(c + i * ldc, c + i * ldc + nj, 0.0f);
    return;
  }
  thread_local std::vector<float> rows, cols;  // the packed panels, reused across calls
  const int64_t row_panels = (mi + kMr - 1) / kMr, col_panels = (nj + kNr - 1) / kNr;
  rows.resize(size_t(row_panels * kMr * kKc));
  cols.resize(size_t(kNr * kKc));
  for (int64_t k0 = 0; k0 < K; k0 += kKc) {
    const int64_t kc = std::min(kKc, K - k0);
    const bool load = accumulate || k0 > 0;
    for (int64_t p = 0; p < row_panels; ++p)
      pack_rows(a, i0 + p * kMr, std::min(kMr, mi - p * kMr), k0, kc, rows.data() + p * kMr * kc);
    for (int64_t q = 0; q < col_panels; ++q) {
      const int64_t nr = std::min(kNr, nj - q * kNr);
      pack_cols(b, j0 + q * kNr, nr, k0, kc, cols.data());
      for (int64_t p = 0; p < row_panels; ++p)
        micro_rows(std::min(kMr, mi - p * kMr), kc, rows.data() + p * kMr * kc, cols.data(), c + p * kMr * ldc + q * kNr,
                   ldc, nr, load);
    }
  }
}

// A product's leading dimensions and its tiles of C. Equal tiles for the shape (513 rows: 5 of
// 103, not 4 of 128 and one of 1), so that the threads get equal work; widths a multiple of 16
// floats. Set by (M, N) alone, never the thread count.
struct Tile {
  int64_t i0, j0, mi, nj;
  bool empty() const { return mi <= 0 || nj <= 0; }  // rounding the width up can leave the last column of tiles empty
};
struct Tiling {
  int64_t la, lb, lc, th, tw, tn, count;
  explicit Tiling(const Gemm& g) {
    const int64_t ca = g.trans_a ? g.M : g.K, cb = g.trans_b ? g.K : g.N;
    la = g.lda ? g.lda : ca, lb = g.ldb ? g.ldb : cb, lc = g.ldc ? g.ldc : g.N;
    const int64_t tm = (g.M + kTileRows - 1) / kTileRows;
    tn = (g.N + kTileCols - 1) / kTileCols;
    th = (g.M + tm - 1) / tm, tw = std::min(kTileCols, ((g.N + tn - 1) / tn + 15) / 16 * 16);
    count = tm * tn;
  }
  Tile tile(const Gemm& g, int64_t t) const {
    const int64_t i0 = (t / tn) * th, j0 = (t % tn) * tw;
    return {i0, j0, std::min(th, g.M - i0), std::min(tw, g.N - j0)};
  }
  std::pair<Operand, Operand> operands(const Gemm& g, const float* A, const float* B, int64_t b) const {
    return {Operand{A + b * g.stride_a, la, g.trans_a}, Operand{B + b * g.stride_b, lb, g.trans_b}};
  }
};

// C's mi x nj block at c (row length lc) = the sums at total (row length lt), or += them.
static void store_sums(const float* total, int64_t lt, float* c, int64_t lc, int64_t mi, int64_t nj, bool accumulate) {
  for (int64_t i = 0; i < mi; ++i) {
    float* row = c + i * lc;
    const float* sum = total + i * lt;
    for (int64_t j = 0; j < nj; ++j) row[j] = accumulate ? row[j] + sum[j] : sum[j];
  }
}

// A batch sum over few tiles (kSpreadTiles): every batch's product of every tile from zero into
// parts (batch-major, M x N each), one job per (tile, batch); then the tree over the batches, in
// row blocks; then into C. Each element's chain and its tree are those of the tile-at-a-time path.
static void spread_batch_sum(const Gemm& g, const Tiling& t, const float* A, const float* B, float* C) {
  const int64_t N = g.N, size = g.M * N;
  Floats parts(size_t(g.batches * size));  // every job writes its tile from zero
  parallel_for(t.count * g.batches, 1, [&](int64_t begin, int64_t end) {
    for (int64_t job = begin; job < end; ++job) {
      const int64_t b = job / t.count;
      const Tile x = t.tile(g, job % t.count);
      if (x.empty()) continue;
      const auto [a, bb] = t.operands(g, A, B, b);
      tile_product(a, bb, x.i0, x.j0, x.mi, x.nj, g.K, false, parts.data() + b * size + x.i0 * N + x.j0, N);
    }
  });
  parallel_for(g.M, 8, [&](int64_t i0, int64_t i1) {
    float* p = parts.data() + i0 * N;
    tree_sum(p, g.batches, (i1 - i0) * N, size);
    store_sums(p, N, C + i0 * t.lc, t.lc, i1 - i0, N, g.accumulate);
  });
}

void gemm_fast(const Gemm& g, const float* A, const float* B, float* C) {
  if (g.M <= 0 || g.N <= 0) return;
  const ProductTimer timer;  // `qloss bench`'s thread-seconds in products (core/profile.h)
  const Tiling t(g);
  const int64_t jobs = g.sum_batches ? t.count : t.count * g.batches;
  const bool tree = g.sum_batches && g.batches > 1 && g.K > 0;
  if (tree && t.count < kSpreadTiles) return spread_batch_sum(g, t, A, B, C);
  parallel_for(jobs, 1, [&](int64_t begin, int64_t end) {
    for (int64_t job = begin; job < end; ++job) {
      const int64_t first = g.sum_batches ? 0 : job / t.count, last = g.sum_batches ? g.batches : first + 1;
      const Tile x = t.tile(g, job % t.count);
      if (x.empty()) continue;
      if (tree) {  // each batch's product from zero, added in core/tree_sum.h's tree, then into C
        thread_local std::vector<float> parts;
        parts.resize(size_t(g.batches * x.mi * x.nj));
        for (int64_t b = 0; b < g.batches; ++b) {
          const auto [a, bb] = t.operands(g, A, B, b);
          tile_product(a, bb, x.i0, x.j0, x.mi, x.nj, g.K, false, parts.data() + b * x.mi * x.nj, x.nj);
        }
        tree_sum(parts.data(), g.batches, x.mi * x.nj);
        store_sums(parts.data(), x.nj, C + x.i0 * t.lc + x.j0, t.lc, x.mi, x.nj, g.accumulate);
        continue;
      }
      for (int64_t b = first; b < last; ++b) {
        const auto [a, bb] = t.operands(g, A, B, b);
        float* c = C + (g.sum_batches ? 0 : b * g.stride_c) + x.i0 * t.lc + x.j0;
        tile_product(a, bb, x.i0, x.j0, x.mi, x.nj, g.K, g.accumulate || (g.sum_batches && b > first), c, t.lc);
      }
    }
  });
}

}  // namespace qloss
