// knn.cpp: blocked distance rows by GEMM, then a bounded selection of the k closest per row.
#include "nn/knn.h"

#include <Eigen/Core>
#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"
#include "core/profile.h"

namespace qloss {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Rows are processed kRows at a time: one (kRows x N) block of distances per job, so memory is
// O(threads * kRows * N) instead of O(B * N * N), and blocks are fixed whatever the thread count.
static constexpr int64_t kRows = 64;

// Selection in one row, in two steps that give exactly the k smallest by (distance, index):
//  1. A bound. The row, padded with +inf to whole groups of kLanes x kDepth, is cut into blocks
//     (lane t of kDepth consecutive kLanes-wide vectors: vertical minima, which vectorise). The
//     k blocks with the smallest minima hold k distinct points at or below the k-th smallest
//     block minimum τ, so the true k-th distance is ≤ τ. For 2500 points, k = 20 and 80 blocks,
//     only ~1 % of the row is ≤ τ.
//  2. The points with distance ≤ τ (all in the blocks with minimum ≤ τ), sorted by (distance,
//     index); the first k.
// A row with a NaN, or with fewer than k candidates, takes the plain one-pass insertion
// (insert_select), the reference this must equal (tests/nn/test_model.cpp, "knn ...").
static constexpr int64_t kLanes = 16, kDepth = 32, kGroup = kLanes * kDepth;
// 8 floats as one value (GCC/Clang vector extension; one AVX register): the vertical minima,
// which GCC 12 does not vectorise from a plain loop, two of them side by side. (A 16-float
// value is one AVX-512 register but is spilled to the stack, lane by lane, on AVX2.)
static constexpr int64_t kVec = 8;
static_assert(kLanes == 2 * kVec, "select_row's minima are two 8-float halves");
using Lanes = float __attribute__((vector_size(kVec * sizeof(float))));

// One pass keeping the k best so far sorted by (distance, index): a later point enters only when
// strictly closer than the current k-th, so equal distances keep the lower index.
static void insert_select(const float* d, int64_t N, int64_t k, float* best, int32_t* order) {
  int64_t held = 0;
  for (int64_t j = 0; j < N; ++j) {
    const float dj = d[j];
    if (held == k && !(dj < best[k - 1])) continue;
    int64_t at = held < k ? held++ : k - 1;
    while (at > 0 && dj < best[at - 1]) {
      best[at] = best[at - 1];
      order[at] = order[at - 1];
      --at;
    }
    best[at] = dj;
    order[at] = int32_t(j);
  }
}

struct RowSelect {
  std::vector<float> minima, best;
  std::vector<uint32_t> keys;
  std::vector<uint64_t> candidates;
  std::vector<int32_t> order;
};

// A non-NaN float as an unsigned integer in the same order: the bits made monotone (negative
// floats flipped whole, others get the sign bit), −0 first turned into +0 so that it ties with +0
// as the comparison does. from_ordered_bits inverts it.
static uint32_t ordered_bits(float x) {
  const float canonical = x + 0.0f;
  uint32_t u;
  std::memcpy(&u, &canonical, sizeof u);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}
static float from_ordered_bits(uint32_t key) {
  const uint32_t u = (key & 0x80000000u) ? (key ^ 0x80000000u) : ~key;
  float x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

// A candidate as one integer ordered by (distance, index).
static uint64_t candidate_key(float distance, int64_t j) {
  return (uint64_t(ordered_bits(distance)) << 32) | uint64_t(uint32_t(j));
}

// d: the row's N distances followed by +inf padding up to a multiple of kGroup.
static void select_row(const float* d, int64_t N, int64_t k, bool bounded, RowSelect& s, int64_t* out) {
  const int64_t groups = (N + kGroup - 1) / kGroup, blocks = groups * kLanes;
  if (bounded && blocks >= k) {
    s.minima.resize(size_t(blocks));
    for (int64_t g = 0; g < groups; ++g) {
      const float* v = d + g * kGroup;
      Lanes m0, m1, x;  // the group's two halves, in registers
      std::memcpy(&m0, v, sizeof x);
      std::memcpy(&m1, v + kVec, sizeof x);
      for (int64_t r = 1; r < kDepth; ++r) {
        std::memcpy(&x, v + r * kLanes, sizeof x);
        m0 = x < m0 ? x : m0;
        std::memcpy(&x, v + r * kLanes + kVec, sizeof x);
        m1 = x < m1 ? x : m1;
      }
      std::memcpy(s.minima.data() + g * kLanes, &m0, sizeof x);
      std::memcpy(s.minima.data() + g * kLanes + kVec, &m1, sizeof x);
    }
    // τ = the k-th smallest minimum: the smallest key T with k keys ≤ T, by bisection over the
    // 32-bit keys (32 branch-free counting passes over the minima, cheaper than a partial sort).
    s.keys.resize(size_t(blocks));
    for (int64_t b = 0; b < blocks; ++b) s.keys[size_t(b)] = ordered_bits(s.minima[size_t(b)]);
    uint64_t lo = 0, hi = 0xffffffffu;
    while (lo < hi) {
      const uint32_t mid = uint32_t((lo + hi) / 2);
      int64_t at_most = 0;
      for (int64_t b = 0; b < blocks; ++b) at_most += s.keys[size_t(b)] <= mid;
      if (at_most >= k)
        hi = mid;
      else
        lo = uint64_t(mid) + 1;
    }
    const float tau = from_ordered_bits(uint32_t(lo));
    // Every point ≤ τ lies in a block whose minimum is ≤ τ: only those (about k) are read.
    s.candidates.clear();
    for (int64_t blk = 0; blk < blocks; ++blk) {
      if (!(s.minima[size_t(blk)] <= tau)) continue;
      const int64_t first = (blk / kLanes) * kGroup + blk % kLanes;
      for (int64_t r = 0; r < kDepth; ++r) {
        const int64_t j = first + r * kLanes;
        if (d[j] <= tau && j < N) s.candidates.push_back(candidate_key(d[j], j));
      }
    }
    if (int64_t(s.candidates.size()) >= k) {
      uint64_t* c = s.candidates.data();  // insertion sort: about k + 3 keys
      for (size_t i = 1; i < s.candidates.size(); ++i) {
        const uint64_t key = c[i];
        size_t at = i;
        for (; at > 0 && c[at - 1] > key; --at) c[at] = c[at - 1];
        c[at] = key;
      }
      for (int64_t j = 0; j < k; ++j) out[j] = int64_t(uint32_t(c[j]));
      return;
    }
  }
  s.best.resize(size_t(k));
  s.order.resize(size_t(k));
  insert_select(d, N, k, s.best.data(), s.order.data());
  for (int64_t j = 0; j < k; ++j) out[j] = s.order[size_t(j)];
}

Indices knn(const Tensor& feat, int64_t k, KnnSelect select) {
  StageTimer timer("knn");  // `qloss bench`'s stage (core/profile.h)
  QLOSS_CHECK(feat.rank() == 3, "knn: features of shape ", feat.shape().str(), ", expected [B, N, D]");
  const int64_t B = feat.size(0), N = feat.size(1), D = feat.size(2);
  QLOSS_CHECK(k >= 1 && k <= N, "knn: k = ", k, " must be in [1, ", N, "] for ", N, " points");
  Indices out{Shape{B, N, k}, std::vector<int64_t>(size_t(B * N * k))};
  std::vector<float> sq(size_t(B * N));
  for (int64_t i = 0; i < B * N; ++i) {
    const float* f = feat.data() + i * D;
    float s = 0.0f;
    for (int64_t d = 0; d < D; ++d) s += f[d] * f[d];
    sq[size_t(i)] = s;
  }
  const int64_t blocks = (N + kRows - 1) / kRows, padded = (N + kGroup - 1) / kGroup * kGroup;
  parallel_for(B * blocks, 1, [&](int64_t begin, int64_t end) {
    RowMatrix dist;
    RowSelect selection;
    std::vector<float> row(size_t(padded), std::numeric_limits<float>::infinity());
    for (int64_t job = begin; job < end; ++job) {
      const int64_t b = job / blocks, i0 = (job % blocks) * kRows, rows = std::min(kRows, N - i0);
      Eigen::Map<const RowMatrix> F(feat.data() + b * N * D, N, D);
      dist.noalias() = F.middleRows(i0, rows) * F.transpose();  // (rows, N) dot products
      const float* sqb = sq.data() + b * N;
      for (int64_t r = 0; r < rows; ++r) {
        const float* dot = dist.data() + r * N;
        const float si = sqb[i0 + r];
        uint32_t nan = 0;
        for (int64_t j = 0; j < N; ++j) {
          row[size_t(j)] = si - 2.0f * dot[j] + sqb[j];
          nan |= uint32_t(row[size_t(j)] != row[size_t(j)]);
        }
        select_row(row.data(), N, k, nan == 0 && select == KnnSelect::kBounded, selection,
                   out.data.data() + ((b * N) + i0 + r) * k);
      }
    }
  });
  return out;
}

}  // namespace qloss
