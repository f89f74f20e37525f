// fast/knn_fast.cpp: the fast tier's k-NN graph — blocked distance rows by GEMM (core/gemm.h),
// then a bounded selection of the k closest per row:
//
//   idx_i = the k indices j with the smallest d_ij = |f_i|² − 2 f_i·f_j + |f_j|², by (d_ij, j)
//
// Plain counterpart: knn_plain (nn/knn.cpp), every distance of a row and a partial sort. Both form
// each distance with the same operations, so they give the same graphs, bit for bit
// (tests/nn/test_model.cpp).
#include "nn/fast/knn_fast.h"

#include "nn/knn.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>
#if defined(__AVX__)
#include <immintrin.h>
#endif

#include "core/buffer.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/parallel.h"
#include "core/profile.h"

namespace qloss {

// Rows are processed kRows at a time: one (kRows x N) block of distances per job, so memory is
// O(threads * kRows * N) instead of O(B * N * N), and blocks are fixed whatever the thread count.
// 48: a multiple of core/fast/gemm_kernel.cpp's register block (12 rows with AVX-512, 6 with AVX2); 64 rows
// left a 4-row remainder and measured slower.
static constexpr int64_t kRows = 48;

// Selection in one row, in two steps that give exactly the k smallest by (distance, index):
//  1. A bound. The row, padded with +inf to whole groups of kLanes x kDepth, is cut into blocks
//     (lane t of kDepth consecutive kLanes-wide vectors: vertical minima, which vectorise; they
//     are taken in the same pass that writes the distances, distance_row). The k blocks with the
//     smallest minima hold k distinct points at or below the k-th smallest block minimum τ, so
//     the true k-th distance is ≤ τ. For 2500 points, k = 20 and 80 blocks, only ~1 % of the row
//     is ≤ τ.
//  2. The points with distance ≤ τ, found by one vector comparison per kLanes points
//     (lanes_at_most), sorted by (distance, index); the first k.
// A row with a NaN, or with fewer than k candidates, takes the plain one-pass insertion
// (insert_select), the reference this must equal (tests/nn/test_model.cpp, "knn ...").
static constexpr int64_t kLanes = 16, kDepth = 32, kGroup = kLanes * kDepth;
static constexpr int kBisections = 16;  // select_row's bound: counting passes over the block minima
// kVec floats as one value (GCC/Clang vector extension; one register): the distances and their
// vertical minima, which GCC 12 does not vectorise from a plain loop. A 16-float value is one
// AVX-512 register but is spilled to the stack, lane by lane, on AVX2: there it is two 8-float
// halves side by side.
#if defined(__AVX512F__)
static constexpr int64_t kVec = 16;
#else
static constexpr int64_t kVec = 8;
#endif
static constexpr int64_t kHalves = kLanes / kVec;
using Lanes = float __attribute__((vector_size(kVec * sizeof(float))));
using LaneBits = int32_t __attribute__((vector_size(kVec * sizeof(int32_t))));  // a comparison's lanes: 0 or −1

// Bit l set when x[l] <= t, for the kLanes floats at x (NaN: not set).
static uint32_t lanes_at_most(const float* x, float t) {
#if defined(__AVX512F__)
  return _mm512_cmp_ps_mask(_mm512_loadu_ps(x), _mm512_set1_ps(t), _CMP_LE_OQ);
#elif defined(__AVX__)
  const __m256 tt = _mm256_set1_ps(t);
  const uint32_t lo = uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(x), tt, _CMP_LE_OQ)));
  const uint32_t hi = uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(x + 8), tt, _CMP_LE_OQ)));
  return lo | (hi << 8);
#else
  uint32_t bits = 0;
  for (int64_t l = 0; l < kLanes; ++l) bits |= uint32_t(x[l] <= t) << l;
  return bits;
#endif
}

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

// Row i's squared distances d[j] = s_i − 2 f_i·f_j + s_j for j < N (d's +inf padding up to a
// multiple of kGroup is left alone) and, in the same pass, the kLanes block minima of each group
// (see above). Returns false when a distance is NaN.
static bool distance_row(const float* dot, float si, const float* sq, int64_t N, float* d, float* minima) {
  const int64_t groups = (N + kGroup - 1) / kGroup;
  const Lanes inf = Lanes{} + std::numeric_limits<float>::infinity();
  LaneBits nan = {};
  bool tail_nan = false;
  for (int64_t g = 0; g < groups; ++g) {
    Lanes m[kHalves];
    for (Lanes& h : m) h = inf;
    for (int64_t r = 0; r < kDepth; ++r) {
      const int64_t j = g * kGroup + r * kLanes;
      if (j >= N) break;  // the rest of the group is padding
      if (j + kLanes > N)  // the last, part-filled vector: its distances one by one
        for (int64_t l = j; l < N; ++l) {
          d[l] = si - 2.0f * dot[l] + sq[l];
          tail_nan |= d[l] != d[l];
        }
      for (int64_t h = 0; h < kHalves; ++h) {
        Lanes x;
        if (j + kLanes <= N) {  // the same arithmetic as the scalar line above, kVec lanes at once
          Lanes t, s;
          std::memcpy(&t, dot + j + h * kVec, sizeof t);
          std::memcpy(&s, sq + j + h * kVec, sizeof s);
          x = si - 2.0f * t + s;
          std::memcpy(d + j + h * kVec, &x, sizeof x);
          nan |= x != x;
        } else {
          std::memcpy(&x, d + j + h * kVec, sizeof x);
        }
        m[h] = x < m[h] ? x : m[h];
      }
    }
    std::memcpy(minima + g * kLanes, m, sizeof m);
  }
  for (int64_t l = 0; l < kVec; ++l) tail_nan |= nan[l] != 0;
  return !tail_nan;
}

// d: the row's N distances followed by +inf padding up to a multiple of kGroup; minima: its block
// minima (distance_row).
static void select_row(const float* d, const float* minima, int64_t N, int64_t k, bool bounded, RowSelect& s,
                       int64_t* out) {
  const int64_t groups = (N + kGroup - 1) / kGroup, blocks = groups * kLanes;
  if (bounded && blocks >= k) {
    // τ: a key T with at least k minima ≤ T, close above the k-th smallest minimum — by bisection
    // over the 32-bit keys between the smallest and the largest minimum (which has all `blocks`
    // ≤ it), branch-free counting passes over the minima, stopped after kBisections. The keys are
    // a float's bits, so the ≤ 2^31 keys from +0 to the padding's +inf end in an interval of 2^15:
    // 2^-8 of a binade, τ within 0.4 % above the exact k-th minimum (a few more candidates, the
    // same result; the 32 passes to the exact one cost more than those candidates).
    s.keys.resize(size_t(blocks));
    uint32_t lo = 0xffffffffu, hi = 0;
    for (int64_t b = 0; b < blocks; ++b) {
      const uint32_t key = ordered_bits(minima[b]);
      s.keys[size_t(b)] = key;
      lo = std::min(lo, key);
      hi = std::max(hi, key);
    }
    const uint32_t* keys = s.keys.data();
    for (int step = 0; step < kBisections && lo < hi; ++step) {
      const uint32_t mid = lo + (hi - lo) / 2;
      int32_t at_most = 0;
      for (int64_t b = 0; b < blocks; ++b) at_most += int32_t(keys[b] <= mid);
      if (at_most >= k)
        hi = mid;
      else
        lo = mid + 1;
    }
    const float tau = from_ordered_bits(hi);
    s.candidates.clear();
    for (int64_t j = 0; j < N; j += kLanes)
      for (uint32_t bits = lanes_at_most(d + j, tau); bits != 0; bits &= bits - 1) {
        const int64_t at = j + __builtin_ctz(bits);
        if (at < N) s.candidates.push_back(candidate_key(d[at], at));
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

Indices knn_fast(const Tensor& feat, int64_t k, KnnSelect select) {
  check_knn_shape(feat, k);
  const int64_t B = feat.size(0), N = feat.size(1), D = feat.size(2);
  Indices out{Shape{B, N, k}, std::vector<int64_t>(size_t(B * N * k))};
  std::vector<float> sq(size_t(B * N));
  for (int64_t i = 0; i < B * N; ++i) {
    const float* f = feat.data() + i * D;
    float s = 0.0f;
    for (int64_t d = 0; d < D; ++d) s += f[d] * f[d];
    sq[size_t(i)] = s;
  }
  // Each shape's features transposed, (D, N): the right operand of its distance products, so that
  // the kernel reads its columns in place.
  Floats ft(size_t(B * D * N));  // written whole below
  parallel_for(B * D, 1, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t b = r / D, d = r % D;
      for (int64_t j = 0; j < N; ++j) ft[size_t(r * N + j)] = feat.data()[(b * N + j) * D + d];
    }
  });
  const int64_t blocks = (N + kRows - 1) / kRows, padded = (N + kGroup - 1) / kGroup * kGroup;
  parallel_for(B * blocks, 1, [&](int64_t begin, int64_t end) {
    // A thread's buffers, kept across its jobs and calls (parallel_for calls this once per job): a
    // fresh (kRows x N) block was memset and faulted in 4 x B x N / kRows times a forward. Kept in
    // the heap they raise the peak RSS by ~10 MB (paper batch 4, 1 thread: they split its free
    // space); made per call, or in mmap'd pages, the 2-thread step was 3 % slower (README,
    // Performance, round 5). The product writes all of dist; distance_row writes row's first N
    // values, and its padding is +inf.
    thread_local Floats dist;
    thread_local RowSelect selection;
    thread_local Floats row;
    dist.resize(size_t(kRows * N));
    selection.minima.resize(size_t(padded / kDepth));
    row.resize(size_t(padded));
    std::fill(row.begin() + N, row.end(), std::numeric_limits<float>::infinity());
    for (int64_t job = begin; job < end; ++job) {
      const int64_t b = job / blocks, i0 = (job % blocks) * kRows, rows = std::min(kRows, N - i0);
      // (rows, N) dot products f_i · f_j (inside this job: the nested loop of gemm_fast is serial)
      gemm_fast({.M = rows, .N = N, .K = D, .accumulate = false}, feat.data() + (b * N + i0) * D,
                ft.data() + b * D * N, dist.data());
      const float* sqb = sq.data() + b * N;
      for (int64_t r = 0; r < rows; ++r) {
        const bool finite = distance_row(dist.data() + r * N, sqb[i0 + r], sqb, N, row.data(), selection.minima.data());
        select_row(row.data(), selection.minima.data(), N, k, finite && select == KnnSelect::kBounded, selection,
                   out.data.data() + ((b * N) + i0 + r) * k);
      }
    }
  });
  return out;
}

static KnnTape* g_tape = nullptr;

KnnTape::KnnTape() : previous_(g_tape) { g_tape = this; }
KnnTape::~KnnTape() { g_tape = previous_; }
KnnTape* KnnTape::active() { return g_tape; }

Indices KnnTape::replay_or_record(const std::function<Indices()>& make) {
  if (replay_) {
    QLOSS_CHECK(next_ < graphs.size(), "knn: the tape holds ", graphs.size(), " graphs");
    return graphs[next_++];
  }
  graphs.push_back(make());
  return graphs.back();
}

}  // namespace qloss
