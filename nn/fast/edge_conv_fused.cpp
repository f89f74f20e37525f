// fast/edge_conv_fused.cpp: the encoder's two fused ops, EdgeConv and the head — for each its
// saved state, *_forward, *_backward and the op that records one on the tape (the math:
// nn/fast/edge_conv_fused.h). Plain counterparts: EdgeConv::forward and EncoderHead::forward in
// the plain tier (nn/edge_conv.cpp), which tests/nn/test_fused.cpp holds them to.
#include "nn/fast/edge_conv_fused.h"

#if defined(__FMA__)
#include <immintrin.h>
#endif
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/autograd.h"
#include "core/buffer.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/profile.h"
#include "core/tree_sum.h"
#include "nn/fast/bn_kernels.h"

namespace qloss {

// Both sides computed, then a select, so that the loops using it have no branch (a multiply under
// a branch is what kept dv_row's loop scalar, in GCC 12's instructions, before it took this form).
static float leaky(float v, float slope) {
  const float negative = v * slope;
  return v > 0.0f ? v : negative;
}

// One edge's activation, leaky(BN(P_i + Q_j)), with one explicit rounding order (fma) so that the
// forward and the backward's argmax search compute the same bits.
static inline float edge_value(float p, float q, float scale, float shift, float slope) {
  return leaky(std::fma(p + q, scale, shift), slope);
}

// A per-thread scratch row of at least n values of type T.
template <class T = float>
static T* scratch(int64_t n) {
  thread_local std::vector<T> buffer;
  if (int64_t(buffer.size()) < n) buffer.resize(size_t(n));
  return buffer.data();
}

// ---- The walks over one point's k edges (forward max, forward centred sum, backward argmax).
// kW channels at a time (16 with AVX-512, else 8) are held in registers across the k neighbours
// (GCC vector values; the neighbours' Q rows are gathered by pointer), then the C mod kW last
// channels one by one. Every lane computes exactly what the scalar code computes for its channel —
// the same operations in the same order, fma included — so the backward's argmax search sees the
// forward's bits, whatever the lane count.
#if defined(__AVX512F__)
static constexpr int64_t kW = 16;
#else
static constexpr int64_t kW = 8;
#endif
using VW = float __attribute__((vector_size(kW * sizeof(float))));
using IW = int32_t __attribute__((vector_size(kW * sizeof(int32_t))));
static inline VW loadw(const float* p) {
  VW v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
static inline void storew(float* p, VW v) { std::memcpy(p, &v, sizeof v); }
static inline VW fmaw(VW a, VW b, VW c) {  // a b + c, one rounding per lane
#if defined(__AVX512F__)
  return VW(_mm512_fmadd_ps(__m512(a), __m512(b), __m512(c)));
#elif defined(__FMA__)
  return VW(_mm256_fmadd_ps(__m256(a), __m256(b), __m256(c)));
#else
  for (int l = 0; l < kW; ++l) a[l] = std::fma(a[l], b[l], c[l]);
  return a;
#endif
}
static inline VW edge_valuew(VW p, VW q, VW scale, VW shift, float slope) {  // edge_value, kW lanes
  const VW v = fmaw(p + q, scale, shift), negative = v * slope;
  return v > 0.0f ? v : negative;
}

// h_c = max over the k edges of leaky(BN(p + q_j)), NaN winning as in max().
static void edge_row_max(const float* p, const float* const* q, int64_t k, const float* scale, const float* shift,
                         float slope, float* h, int64_t C) {
  int64_t c = 0;
  for (; c + kW <= C; c += kW) {
    const VW pc = loadw(p + c), sc = loadw(scale + c), sh = loadw(shift + c);
    VW best = edge_valuew(pc, loadw(q[0] + c), sc, sh, slope);
    for (int64_t j = 1; j < k; ++j) {
      const VW v = edge_valuew(pc, loadw(q[j] + c), sc, sh, slope);
      best = ((v > best) | (v != v)) ? v : best;
    }
    storew(h + c, best);
  }
  for (; c < C; ++c) {
    float best = edge_value(p[c], q[0][c], scale[c], shift[c], slope);
    for (int64_t j = 1; j < k; ++j) {
      const float v = edge_value(p[c], q[j][c], scale[c], shift[c], slope);
      best = (v > best || v != v) ? v : best;
    }
    h[c] = best;
  }
}

// acc_c += Σ_j (p + q_j − mean)², the float sum over j in order, then added in double.
static void edge_row_centred(const float* p, const float* const* q, int64_t k, const float* mean, double* acc,
                             int64_t C) {
  int64_t c = 0;
  for (; c + kW <= C; c += kW) {
    const VW pc = loadw(p + c), m = loadw(mean + c);
    VW sum = VW{};
    for (int64_t j = 0; j < k; ++j) {
      const VW d = pc + loadw(q[j] + c) - m;
      sum = sum + d * d;
    }
    for (int l = 0; l < kW; ++l) acc[c + l] += sum[l];
  }
  for (; c < C; ++c) {
    float sum = 0.0f;
    for (int64_t j = 0; j < k; ++j) {
      const float d = p[c] + q[j][c] - mean[c];
      sum += d * d;
    }
    acc[c] += sum;
  }
}

// The backward's walk, slots last to first: slot_c = the first j whose value is the output h_c
// (NaN: the first NaN), ystar_c = p + q there, sq_c = Σ_j q_j (summed from j = k − 1 down).
static void edge_row_argmax(const float* p, const float* const* q, int64_t k, const float* h, const float* scale,
                            const float* shift, float slope, uint16_t* slot, float* ystar, float* sq, int64_t C) {
  int64_t c = 0;
  for (; c + kW <= C; c += kW) {
    const VW pc = loadw(p + c), hc = loadw(h + c), sc = loadw(scale + c), sh = loadw(shift + c);
    const IW hnan = hc != hc;
    IW at = IW{};
    VW ys = VW{}, sum = VW{};
    for (int64_t j = k - 1; j >= 0; --j) {
      const VW qj = loadw(q[j] + c), v = edge_valuew(pc, qj, sc, sh, slope);
      const IW hit = (v == hc) | ((v != v) & hnan);
      at = hit ? IW{} + int32_t(j) : at;
      ys = hit ? pc + qj : ys;
      sum = sum + qj;
    }
    for (int l = 0; l < kW; ++l) slot[c + l] = uint16_t(at[l]);
    storew(ystar + c, ys);
    storew(sq + c, sum);
  }
  for (; c < C; ++c) {
    int32_t at = 0;
    float ys = 0.0f, sum = 0.0f;
    for (int64_t j = k - 1; j >= 0; --j) {
      const float v = edge_value(p[c], q[j][c], scale[c], shift[c], slope);
      if (v == h[c] || (v != v && h[c] != h[c])) at = int32_t(j), ys = p[c] + q[j][c];
      sum += q[j][c];
    }
    slot[c] = uint16_t(at);
    ystar[c] = ys;
    sq[c] = sum;
  }
}

// One row's dv_c = g_c · leaky'(h_c) (leaky keeps the sign), and the BN sums Σ dv += dv_c and
// Σ dv x̂ += dv_c (y*_c − mean_c) rstd_c, in double. Restrict-qualified, the factor a select: the
// loop vectorises (a multiply under a branch, or possibly aliased sums, kept it scalar).
static void dv_row(const float* __restrict g, const float* __restrict h, const float* __restrict ystar,
                   const double* __restrict mean, const double* __restrict rstd, float slope, float* __restrict dv,
                   double* __restrict sum, double* __restrict sum_x, int64_t C) {
  for (int64_t c = 0; c < C; ++c) {
    const float factor = h[c] > 0.0f ? 1.0f : slope;
    const float d = g[c] * factor;
    dv[c] = d;
    sum[c] += d;
    sum_x[c] += double(d) * ((double(ystar[c]) - mean[c]) * rstd[c]);
  }
}

// The per-channel terms of dP and dQ (edge_conv_backward), and one row of them: [dP_r | dQ_r] from
// p = [P_r | Q_r], sq = Σ_j Q_j, dv_r, G_r, SP_r and cnt_r incoming edges, in double, one rounding
// to float. Restrict-qualified so that the loop vectorises.
struct DpqTerms {
  const double *mean, *rstd, *k, *mg, *mgx;
  double kk;  // the neighbours per point
};
static void dpq_row(const DpqTerms& t, const float* __restrict p, const float* __restrict sq,
                    const float* __restrict dv, const float* __restrict G, const float* __restrict SP, double nj,
                    float* __restrict out, int64_t C) {
  const double *__restrict mean = t.mean, *__restrict rstd = t.rstd, *__restrict kc = t.k, *__restrict mg = t.mg,
                           *__restrict mgx = t.mgx;
  const double kk = t.kk;
  for (int64_t c = 0; c < C; ++c) {
    const double m = mean[c], rs = rstd[c];
    out[c] = float(kc[c] * (dv[c] - kk * mg[c] - mgx[c] * rs * (kk * (p[c] - m) + sq[c])));
    out[C + c] = float(kc[c] * (G[c] - nj * mg[c] - mgx[c] * rs * (SP[c] + nj * (p[C + c] - m))));
  }
}

// The k neighbours' Q rows of row r, as pointers into PQ (B N, 2C), in a per-thread scratch.
static const float* const* neighbour_q(const float* PQ, const int32_t* NB, int64_t r, int64_t k, int64_t C) {
  const float** q = scratch<const float*>(k);
  for (int64_t j = 0; j < k; ++j) q[j] = PQ + int64_t(NB[r * k + j]) * 2 * C + C;
  return q;
}

// ---- edge_conv: feat (B, N, D), neighbours (B, N, k) -> h (B, N, C); W = [W1 | W2] (C, 2D).

// What the backward needs: the inputs, P and Q, the neighbour rows and the BN terms.
struct EdgeConvSaved {
  Tensor feat, weight, gamma;
  std::vector<int32_t, NoZeroAllocator<int32_t>> nbr;  // (B N k): the global row b N + j of each edge's neighbour j
  std::vector<int32_t> cnt;  // (B N): incoming edges per point
  Floats wcat;  // (2C, D): rows [0, C) = W1 − W2 (applied to f_i), [C, 2C) = W2 (to f_j)
  Floats pq;    // (B N, 2C): row r = [P_r | Q_r], written whole by the product
  BnTerms t;
  int64_t B, N, D, C, k, rows;
  float slope;
};

// Forward: P and Q by one GEMM, the BN statistics (Σ y from per-point sums, Σ (y − μ)² per edge),
// then h_rc = max over j of leaky(BN(P_r + Q_j)) into H (B N, C). Fills s.wcat, s.pq and s.t.
static void edge_conv_forward(EdgeConvSaved& s, const float* feat, const float* w, const BnLayer& bn, float* H) {
  const int64_t D = s.D, C = s.C, k = s.k, rows = s.rows;
  const float slope = s.slope;
  s.wcat.resize(size_t(2 * C * D));
  for (int64_t c = 0; c < C; ++c)
    for (int64_t d = 0; d < D; ++d) {
      s.wcat[size_t(c * D + d)] = w[c * 2 * D + d] - w[c * 2 * D + D + d];
      s.wcat[size_t((C + c) * D + d)] = w[c * 2 * D + D + d];
    }
  s.pq.resize(size_t(rows * 2 * C));
  Gemm{.trans_b = true, .M = rows, .N = 2 * C, .K = D, .accumulate = false}.run(feat, s.wcat.data(), s.pq.data());
  const float* PQ = s.pq.data();
  const int32_t* NB = s.nbr.data();

  s.t = bn_terms(
      bn, rows * k,
      [&] {  // Σ over edges of P_i + Q_j = k Σ_i P_i + Σ_j cnt_j Q_j: per point, no edge pass
        const double kk = double(k);
        return channel_sums(s.B, s.N, C, [&](int64_t r, double* acc) {
          const float* p = PQ + r * 2 * C;
          const double nj = double(s.cnt[size_t(r)]);
          for (int64_t c = 0; c < C; ++c) acc[c] += kk * double(p[c]) + nj * double(p[C + c]);
        });
      },
      [&](const std::vector<double>& mean) {
        std::vector<float> m(mean.begin(), mean.end());
        return channel_sums(s.B, s.N, C, [&](int64_t r, double* acc) {
          edge_row_centred(PQ + r * 2 * C, neighbour_q(PQ, NB, r, k, C), k, m.data(), acc, C);
        });
      });

  // h_rc = max over j of leaky(BN(P_r + Q_j)), NaN winning as in max(). The backward finds the
  // argmax again (the first j reaching the maximum) instead of storing it.
  const BnTerms& t = s.t;
  parallel_for(rows, kRowGrain, [&](int64_t r0, int64_t r1) {
    const float *scale = t.scale.data(), *shift = t.shift.data();
    for (int64_t r = r0; r < r1; ++r)
      edge_row_max(PQ + r * 2 * C, neighbour_q(PQ, NB, r, k, C), k, scale, shift, slope, H + r * C, C);
  });
}

// Backward, with g = dL/dh (B N, C) and H the forward's output; gradients accumulate, may be null.
// At each row's argmax edge dv = g · leaky'(h); BN's coefficients from [Σ dv | Σ dv x̂]; then in
// closed form from per-point sums (no per-edge gradient is stored), with dy_ij = k (dv_ij − mg − x̂_ij mgx):
//   dP_r = Σ_j dy_rj,   dQ_j = Σ_{i: j ∈ N(i)} dy_ij,   dW1 = dPᵀ f,   dW2 = (dQ − dP)ᵀ f,   df = dpq wcat.
static void edge_conv_backward(const EdgeConvSaved& s, const float* g, const float* H, float* gf, float* gw,
                               float* ggamma, float* gbeta) {
  const int64_t B = s.B, N = s.N, D = s.D, C = s.C, k = s.k, rows = s.rows;
  const float slope = s.slope;
  const BnTerms& t = s.t;
  const float* PQ = s.pq.data();
  const int32_t* NB = s.nbr.data();
  // One pass per row: A[r, c], the first neighbour slot whose value is the output (NaN: the
  // first NaN; slots visited last to first, so the lowest match is written last) and y* =
  // P_r + Q_A there; then dv = dL/d(BN output) at that edge, and sums = [Σ dv | Σ dv x̂].
  // The same walk sums the neighbours' Q: SQ_r = Σ_{j ∈ N(r)} Q_j, for dP below.
  // Written whole by the walk below (the buffers of this function are not zeroed where nothing
  // reads them before they are written: in the paper model that was ~25 MB of memset a backward,
  // on one thread while the other waited).
  std::vector<uint16_t, NoZeroAllocator<uint16_t>> arg(size_t(rows * C));
  Floats dv(size_t(rows * C)), SQ(size_t(rows * C));
  uint16_t* A = arg.data();
  const std::vector<double> sums = channel_sums(B, N, 2 * C, [&](int64_t r, double* acc) {
    const float *scale = t.scale.data(), *shift = t.shift.data();
    const float *p = PQ + r * 2 * C, *h = H + r * C;
    float* ystar = scratch(C);
    edge_row_argmax(p, neighbour_q(PQ, NB, r, k, C), k, h, scale, shift, slope, A + r * C, ystar, SQ.data() + r * C, C);
    dv_row(g + r * C, h, ystar, t.mean.data(), t.rstd.data(), slope, dv.data() + r * C, acc, acc + C, C);
  });
  const BnGrad bg = bn_grad(t, sums, s.gamma.data(), ggamma, gbeta);
  if (!gf && !gw) return;

  // Per target point j: cnt_j incoming edges, G_j = Σ dv routed to j, SP_j = Σ_{i→j} P_i.
  // One task per (shape, block of 64 channels) walks all edges in order: no write conflicts.
  // Float sums of ~k terms: these are the small correction terms of the BN backward. A shape's
  // edges stay inside its rows, so each task first zeroes its own block of G and SP.
  const int64_t blocks = (C + 63) / 64;
  Floats G(size_t(rows * C)), SP(size_t(rows * C));
  parallel_for(B * blocks, 1, [&](int64_t t0, int64_t t1) {
    for (int64_t task = t0; task < t1; ++task) {
      const int64_t b = task / blocks, c0 = (task % blocks) * 64, c1 = std::min(C, c0 + 64);
      for (int64_t r = b * N; r < (b + 1) * N; ++r) {
        std::fill(G.begin() + r * C + c0, G.begin() + r * C + c1, 0.0f);
        std::fill(SP.begin() + r * C + c0, SP.begin() + r * C + c1, 0.0f);
      }
      for (int64_t r = b * N; r < (b + 1) * N; ++r) {
        const float* p = PQ + r * 2 * C;
        for (int64_t j = 0; j < k; ++j) {
          float* sp = SP.data() + int64_t(NB[r * k + j]) * C;
          for (int64_t c = c0; c < c1; ++c) sp[c] += p[c];
        }
        for (int64_t c = c0; c < c1; ++c) G[size_t(int64_t(NB[r * k + A[r * C + c]]) * C + c)] += dv[size_t(r * C + c)];
      }
    }
  });
  // Summing dy_ij = k (dv_ij − mg − mgx rstd (P_i + Q_j − mean)) over an edge set gives
  // dP_r = k (dv_r − k mg − mgx rstd (k (P_r − mean) + Σ_j Q_j)),
  // dQ_j = k (G_j − cnt_j mg − mgx rstd (SP_j + cnt_j (Q_j − mean))).
  Floats dpq(size_t(rows * 2 * C));
  const DpqTerms terms{t.mean.data(), t.rstd.data(), bg.k.data(), bg.mg.data(), bg.mgx.data(), double(k)};
  parallel_for(rows, kRowGrain, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r)
      dpq_row(terms, PQ + r * 2 * C, SQ.data() + r * C, dv.data() + r * C, G.data() + r * C, SP.data() + r * C,
              double(s.cnt[size_t(r)]), dpq.data() + r * 2 * C, C);
  });
  if (gw) {
    // W = [W1 | W2] with P = f (W1 − W2)ᵀ and Q = f W2ᵀ: dW1 = dPᵀ f and dW2 = (dQ − dP)ᵀ f. The
    // difference is taken per row, before the sums over shapes, so each shape's product is formed
    // alone and the shapes' products added in core/tree_sum.h's tree (a shard sums its own part).
    Floats dqp(size_t(rows * C));  // dQ − dP
    parallel_for(rows, kRowGrain, [&](int64_t r0, int64_t r1) {
      for (int64_t r = r0; r < r1; ++r) {
        const float* d = dpq.data() + r * 2 * C;
        for (int64_t c = 0; c < C; ++c) dqp[size_t(r * C + c)] = d[C + c] - d[c];
      }
    });
    Gemm{.trans_a = true, .M = C, .N = D, .K = N, .batches = B, .stride_a = N * 2 * C, .stride_b = N * D,
         .sum_batches = true, .lda = 2 * C, .ldc = 2 * D}
        .run(dpq.data(), s.feat.data(), gw);  // dW1 = dPᵀ f, columns [0, D) of W
    Gemm{.trans_a = true, .M = C, .N = D, .K = N, .batches = B, .stride_a = N * C, .stride_b = N * D,
         .sum_batches = true, .ldc = 2 * D}
        .run(dqp.data(), s.feat.data(), gw + D);  // dW2, columns [D, 2D)
  }
  if (gf) Gemm{.M = rows, .N = D, .K = 2 * C}.run(dpq.data(), s.wcat.data(), gf);  // df = dpq wcat
}

Tensor edge_conv(const Tensor& feat, const Indices& neighbours, const Conv2d& conv, BatchNorm& bn, float slope) {
  StageTimer timer("edge features");  // `qloss bench`'s stage (core/profile.h); the backward is in "backward"
  QLOSS_CHECK(feat.rank() == 3, "edge_conv: features of shape ", feat.shape().str(), ", expected [B, N, D]");
  const int64_t B = feat.size(0), N = feat.size(1), D = feat.size(2), C = conv.out_channels;
  QLOSS_CHECK(neighbours.shape.rank == 3 && neighbours.shape[0] == B && neighbours.shape[1] == N,
              "edge_conv: neighbours of shape ", neighbours.shape.str(), " for features ", feat.shape().str());
  const int64_t k = neighbours.shape[2], rows = B * N;
  QLOSS_CHECK(k >= 1 && k <= 65535, "edge_conv: k = ", k, " must be in [1, 65535]");
  QLOSS_CHECK(conv.in_channels == 2 * D && !conv.bias.defined() && bn.channels == C, "edge_conv: a conv ",
              conv.weight.shape().str(), " and BN of ", bn.channels, " channels do not fit features of ", D,
              " channels (the conv must be 2D -> C without bias)");
  EdgeConvSaved s{feat, conv.weight, bn.weight, decltype(EdgeConvSaved::nbr)(size_t(rows * k)), std::vector<int32_t>(size_t(rows), 0),
                  {}, {}, {}, B, N, D, C, k, rows, slope};
  // The global neighbour rows and the incoming-edge counts, one task per shape (a shape's edges
  // point into its own rows only); a bad index is reported after the loop, the first one found.
  std::vector<char> bad(size_t(B), 0);
  parallel_for(B, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b)
      for (int64_t e = b * N * k; e < (b + 1) * N * k; ++e) {
        const int64_t j = neighbours.data[size_t(e)];
        if (j < 0 || j >= N) {
          bad[size_t(b)] = 1;
          continue;
        }
        s.nbr[size_t(e)] = int32_t(b * N + j);
        ++s.cnt[size_t(b * N + j)];
      }
  });
  if (std::find(bad.begin(), bad.end(), 1) != bad.end())
    for (int64_t e = 0; e < rows * k; ++e) {
      const int64_t j = neighbours.data[size_t(e)];
      QLOSS_CHECK(j >= 0 && j < N, "edge_conv: neighbour index ", j, " out of range [0, ", N, ")");
    }
  Tensor h = empty_like_shape({B, N, C});
  edge_conv_forward(s, feat.data(), conv.weight.data(), bn_layer(bn), h.data());
  record(h, Op::edge_conv, {feat, conv.weight, bn.weight, bn.bias}, [s = std::move(s), beta = bn.bias](TensorImpl& out) {
    edge_conv_backward(s, out.grad.data(), out.data.data(), grad_or_null(s.feat), grad_or_null(s.weight),
                       grad_or_null(s.gamma), grad_or_null(beta));
  });
  return h;
}

// One point's row of the head's max: v = leaky(BN(y)); the first point sets best and a, a later
// one replaces them when strictly larger, or NaN over a number (a NaN stays). kW channels at a
// time as GCC vector values, as in the EdgeConv walks: the plain loop, selects and all, stayed
// scalar (GCC 12's instructions at its hot addresses were single-float ones and branches). Every
// lane computes what the scalar tail computes for its channel (a multiply and an add, no fma).
static void head_max_row(const float* __restrict y, const float* __restrict scale, const float* __restrict shift,
                         float slope, int32_t i, float* __restrict best, int32_t* __restrict a, int64_t n) {
  const IW first = IW{} - int32_t(i == 0), at = IW{} + i;  // first: every lane taken
  int64_t c = 0;
  for (; c + kW <= n; c += kW) {
    const VW x = loadw(y + c) * loadw(scale + c) + loadw(shift + c), negative = x * slope;
    const VW v = x > 0.0f ? x : negative, held = loadw(best + c);
    const IW take = first | (v > held) | ((v != v) & (held == held));
    storew(best + c, take ? v : held);
    IW was;
    std::memcpy(&was, a + c, sizeof was);
    was = take ? at : was;
    std::memcpy(a + c, &was, sizeof was);
  }
  for (; c < n; ++c) {
    const float v = leaky(y[c] * scale[c] + shift[c], slope), held = best[c];
    const bool take = (i == 0) | (v > held) | ((v != v) & (held == held));
    best[c] = take ? v : held;
    a[c] = take ? i : a[c];
  }
}

// ---- conv_bn_lrelu_max (the head): x (B, N, D) -> out (B, C) = max over points of LeakyReLU(BN(x Wᵀ)).

// What the backward needs: x, W, γ, the argmax point and the conv output there, the BN terms.
struct HeadSaved {
  Tensor x, weight, gamma;
  std::vector<int32_t> arg;   // (B, C): the point of the max
  std::vector<float> yarg;    // (B, C): y = x Wᵀ at that point
  BnTerms t;
  int64_t B, N, D, C, rows;
  float slope;
};

// Forward: y (B N, C) = x Wᵀ, the BN statistics of y, the max over points of leaky(BN(y)) into out
// (B, C); keeps only the argmax and y there (B·C values), not the (B N, C) matrix.
static void conv_bn_lrelu_max_forward(HeadSaved& s, const float* x, const float* W, const BnLayer& bn, float* out) {
  const int64_t B = s.B, N = s.N, D = s.D, C = s.C, rows = s.rows;
  const float slope = s.slope;
  Floats y(size_t(rows * C));  // written whole by the product
  Gemm{.trans_b = true, .M = rows, .N = C, .K = D, .accumulate = false}.run(x, W, y.data());
  const float* Y = y.data();
  s.t = bn_terms(
      bn, rows,
      [&] {
        return channel_sums(s.B, s.N, C, [&](int64_t r, double* acc) {
          for (int64_t c = 0; c < C; ++c) acc[c] += Y[r * C + c];
        });
      },
      [&](const std::vector<double>& mean) {
        return channel_sums(s.B, s.N, C, [&](int64_t r, double* acc) {
          for (int64_t c = 0; c < C; ++c) {
            const double d = Y[r * C + c] - mean[size_t(c)];
            acc[c] += d * d;
          }
        });
      });
  const BnTerms& t = s.t;

  // out_bc = max over points of leaky(BN(y)); one task per (shape, block of 256 channels).
  s.arg.resize(size_t(B * C));
  const int64_t blocks = (C + 255) / 256;
  parallel_for(B * blocks, 1, [&](int64_t t0, int64_t t1) {
    for (int64_t task = t0; task < t1; ++task) {
      const int64_t b = task / blocks, c0 = (task % blocks) * 256, c1 = std::min(C, c0 + 256);
      float* best = out + b * C;
      int32_t* a = s.arg.data() + b * C;
      for (int64_t i = 0; i < N; ++i)
        head_max_row(Y + (b * N + i) * C + c0, t.scale.data() + c0, t.shift.data() + c0, slope, int32_t(i),
                     best + c0, a + c0, c1 - c0);
    }
  });
  s.yarg.resize(size_t(B * C));
  for (int64_t b = 0; b < B; ++b)
    for (int64_t c = 0; c < C; ++c) s.yarg[size_t(b * C + c)] = Y[(b * N + s.arg[size_t(b * C + c)]) * C + c];
}

// Backward, with g = dL/dout (B, C); gradients accumulate and may be null. BN's backward with g at
// the argmax point only: dy_rc = k_c g'_rc + α_c + β_c (y_rc − μ_c) — sparse (g' is nonzero at the
// argmax only), constant, and linear in the centred input, since y_r − μ = (x_r − x̄) Wᵀ. So neither
// dy nor a (B N, C) product is formed:
//   dW = Σ_b k g x_(b, argmax) + α (n x̄)ᵀ + diag(β) W S,   S = Σ_r (x_r − x̄)ᵀ (x_r − x̄)
//   dx_r = Σ_{c: argmax = r} k_c g_bc W_c + αᵀ W + (x_r − x̄) Wᵀ diag(β) W
// — two D x D products over the rows instead of two C x D ones (C = 1024, D = 320 in the paper
// model), exact up to rounding; centring keeps the sums free of cancellation.
static void conv_bn_lrelu_max_backward(const HeadSaved& s, const float* g, float* gx, float* gw, float* ggamma,
                                       float* gbeta) {
  const int64_t B = s.B, N = s.N, D = s.D, C = s.C, rows = s.rows;
  const float slope = s.slope;
  const BnTerms& t = s.t;
  const float *W = s.weight.data(), *X = s.x.data();
  const int32_t* A = s.arg.data();
  std::vector<double> sums(size_t(std::max<int64_t>(B, 1) * 2 * C), 0.0);  // per shape, then the tree
  std::vector<float> kd(size_t(B * C));  // dy at the argmax, less the dense terms: k_c g'_bc
  for (int64_t b = 0; b < B; ++b)
    for (int64_t c = 0; c < C; ++c) {
      const float yv = s.yarg[size_t(b * C + c)];
      const float v = yv * t.scale[size_t(c)] + t.shift[size_t(c)];
      const float d = g[b * C + c] * (v > 0.0f ? 1.0f : slope);
      kd[size_t(b * C + c)] = d;
      sums[size_t(b * 2 * C + c)] = d;
      sums[size_t(b * 2 * C + C + c)] = double(d) * ((double(yv) - t.mean[size_t(c)]) * t.rstd[size_t(c)]);
    }
  tree_sum(sums.data(), B, 2 * C);
  sums.resize(size_t(2 * C));
  const BnGrad bg = bn_grad(t, sums, s.gamma.data(), ggamma, gbeta);
  if (!gx && !gw) return;
  const bool dense = t.training;  // eval mode: α = β = 0, dy is the sparse part alone
  std::vector<float> alpha(static_cast<size_t>(C)), betac(static_cast<size_t>(C));
  for (int64_t c = 0; c < C; ++c) {
    const size_t cc = size_t(c);
    for (int64_t b = 0; b < B; ++b) kd[size_t(b * C + c)] = float(bg.k[cc] * kd[size_t(b * C + c)]);
    alpha[cc] = float(-bg.k[cc] * bg.mg[cc]);
    betac[cc] = float(-bg.k[cc] * bg.mgx[cc] * t.rstd[cc]);
  }
  // The dense terms (training only): x̄, the centred input and the D x D products.
  std::vector<float> xsumf, constant;
  Floats xc, WS, M;  // written whole: the centring loop, the products (accumulate = false)
  if (dense) {
    std::vector<double> xsum = channel_sums(B, N, D, [&](int64_t r, double* acc) {
      for (int64_t d = 0; d < D; ++d) acc[d] += X[r * D + d];
    });
    if (t.sharded) batch_comm().sum(xsum.data(), D);  // the whole batch's x̄: every shard centres on it
    std::vector<float> xbar(static_cast<size_t>(D));
    xsumf.resize(size_t(D));
    for (int64_t d = 0; d < D; ++d)
      xbar[size_t(d)] = float(xsum[size_t(d)] / t.n), xsumf[size_t(d)] = float(xsum[size_t(d)]);
    xc.resize(size_t(rows * D));
    parallel_for(rows, kRowGrain, [&](int64_t r0, int64_t r1) {
      for (int64_t r = r0; r < r1; ++r)
        for (int64_t d = 0; d < D; ++d) xc[size_t(r * D + d)] = X[r * D + d] - xbar[size_t(d)];
    });
    if (gw) {  // WS = W S
      Floats S(size_t(D * D));
      WS.resize(size_t(C * D));
      Gemm{.trans_a = true, .M = D, .N = D, .K = N, .batches = B, .stride_a = N * D, .stride_b = N * D,
           .sum_batches = true, .accumulate = false}
          .run(xc.data(), xc.data(), S.data());
      if (t.sharded) batch_comm().sum(S.data(), D * D);  // the whole batch's S
      Gemm{.M = C, .N = D, .K = D, .accumulate = false}.run(W, S.data(), WS.data());
    }
    if (gx) {  // M = Wᵀ diag(β) W, constant = αᵀ W
      std::vector<float> WB(size_t(C * D));
      M.resize(size_t(D * D));
      constant.assign(size_t(D), 0.0f);
      for (int64_t c = 0; c < C; ++c)
        for (int64_t d = 0; d < D; ++d) {
          WB[size_t(c * D + d)] = betac[size_t(c)] * W[c * D + d];
          constant[size_t(d)] += alpha[size_t(c)] * W[c * D + d];
        }
      Gemm{.trans_a = true, .M = D, .N = D, .K = C, .accumulate = false}.run(W, WB.data(), M.data());
    }
  }
  if (gw) {
    // The sparse part Σ_b k g_bc x_(b, argmax): per shape, added in the shapes' tree (and sharded,
    // across the ranks, so that rank 0 can add the whole batch's dW and the others nothing: see
    // bn_grad); then dW_c = dense_c + sparse_c.
    std::vector<float> sparse(size_t(C * D));
    parallel_for(C, 16, [&](int64_t c0, int64_t c1) {
      std::vector<float> parts(size_t(std::max<int64_t>(B, 1) * D));
      for (int64_t c = c0; c < c1; ++c) {
        for (int64_t b = 0; b < B; ++b) {
          const float kv = kd[size_t(b * C + c)];
          const float* xr = X + (b * N + A[b * C + c]) * D;
          for (int64_t d = 0; d < D; ++d) parts[size_t(b * D + d)] = kv * xr[d];
        }
        tree_sum(parts.data(), B, D);
        std::copy(parts.begin(), parts.begin() + D, sparse.begin() + c * D);
      }
    });
    if (t.sharded) batch_comm().sum(sparse.data(), C * D);
    if (!t.sharded || batch_comm().rank() == 0)
      parallel_for(C, 16, [&](int64_t c0, int64_t c1) {
        for (int64_t c = c0; c < c1; ++c) {
          float* row = gw + c * D;
          const float* sp = sparse.data() + c * D;
          if (dense) {
            const float* ws = WS.data() + c * D;
            const float bc = betac[size_t(c)], ac = alpha[size_t(c)];
            for (int64_t d = 0; d < D; ++d) row[d] += (bc * ws[d] + ac * xsumf[size_t(d)]) + sp[d];
          } else {
            for (int64_t d = 0; d < D; ++d) row[d] += sp[d];
          }
        }
      });
  }
  if (gx) {
    if (dense) {
      Gemm{.M = rows, .N = D, .K = D}.run(xc.data(), M.data(), gx);
      parallel_for(rows, kRowGrain, [&](int64_t r0, int64_t r1) {
        for (int64_t r = r0; r < r1; ++r)
          for (int64_t d = 0; d < D; ++d) gx[r * D + d] += constant[size_t(d)];
      });
    }
    // The sparse part: one task per shape, channels in order (several channels may share
    // an argmax row).
    parallel_for(B, 1, [&](int64_t b0, int64_t b1) {
      for (int64_t b = b0; b < b1; ++b)
        for (int64_t c = 0; c < C; ++c) {
          const float kv = kd[size_t(b * C + c)];
          float* xr = gx + (b * N + A[b * C + c]) * D;
          for (int64_t d = 0; d < D; ++d) xr[d] += kv * W[c * D + d];
        }
    });
  }
}

Tensor conv_bn_lrelu_max(const Tensor& x, const Conv2d& conv, BatchNorm& bn, float slope) {
  QLOSS_CHECK(x.rank() == 3, "conv_bn_lrelu_max: input of shape ", x.shape().str(), ", expected [B, N, D]");
  const int64_t B = x.size(0), N = x.size(1), D = x.size(2), C = conv.out_channels, rows = B * N;
  QLOSS_CHECK(conv.in_channels == D && !conv.bias.defined() && bn.channels == C, "conv_bn_lrelu_max: a conv ",
              conv.weight.shape().str(), " and BN of ", bn.channels, " channels do not fit input ", x.shape().str());
  QLOSS_CHECK(N >= 1, "conv_bn_lrelu_max: no points");
  HeadSaved s{x, conv.weight, bn.weight, {}, {}, {}, B, N, D, C, rows, slope};
  Tensor out = empty_like_shape({B, C});
  conv_bn_lrelu_max_forward(s, x.data(), conv.weight.data(), bn_layer(bn), out.data());
  record(out, Op::conv_bn_lrelu_max, {x, conv.weight, bn.weight, bn.bias}, [s = std::move(s), beta = bn.bias](TensorImpl& o) {
    conv_bn_lrelu_max_backward(s, o.grad.data(), grad_or_null(s.x), grad_or_null(s.weight), grad_or_null(s.gamma),
                               grad_or_null(beta));
  });
  return out;
}

}  // namespace qloss
