// bn_kernels.h: BatchNorm's arithmetic, written once and used by the plain layer (batch_norm,
// nn/batchnorm.cpp) and every fused op with a BN inside (edge_conv, conv_bn_lrelu_max,
// bn_relu_conv): the per-channel statistics and affine, the running-statistics update and
// num_batches_tracked (bn_terms), the backward's coefficients (bn_grad) and the dx of one value
// (BnChannel::dx; bn_add_input_grad over a channel-first tensor) — and the deterministic
// reductions those ops (and patch_input) sum with. Internal to nn/. The formulas: nn/batchnorm.h.
//
// Data-parallel training (core/batch_comm.h) hooks in here: with R > 1 ranks, each op sees its
// shard of the batch, and bn_terms / bn_grad add the ranks' partial sums so that every shard is
// normalised with the whole batch's statistics and back-propagates the whole batch's Σ g and
// Σ g x̂; the ops stay unaware of it (the head's closed form alone adds its own whole-batch sums:
// nn/edge_conv.cpp). Every sum here is per shape, then core/tree_sum.h's tree over the shapes.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/autograd.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/batch_comm.h"
#include "core/tree_sum.h"
#include "nn/batchnorm.h"

namespace qloss {

inline constexpr int64_t kRowGrain = 16;  // rows (points) per parallel chunk

// Per-channel sums over the N rows of each of B shapes (row r = b N + i): body(r, acc) adds row r's
// contribution to acc[0, width). Each shape's rows are cut into fixed chunks whose partials are
// added in chunk order, and the B shapes' sums in core/tree_sum.h's tree: deterministic, and a
// shard of shapes sums as it does inside the whole batch (core/batch_comm.h).
template <class Body>
std::vector<double> channel_sums(int64_t B, int64_t N, int64_t width, Body&& body) {
  const int64_t per = chunk_count(N, kRowGrain);
  std::vector<double> partial(size_t(B * per * width), 0.0), shapes(size_t(std::max<int64_t>(B, 1) * width), 0.0);
  parallel_for(B * per, 1, [&](int64_t j0, int64_t j1) {
    for (int64_t j = j0; j < j1; ++j) {
      const int64_t b = j / per, r0 = b * N + (j % per) * kRowGrain, r1 = std::min(b * N + N, r0 + kRowGrain);
      double* acc = partial.data() + j * width;
      for (int64_t r = r0; r < r1; ++r) body(r, acc);
    }
  });
  for (int64_t b = 0; b < B; ++b)
    for (int64_t ch = 0; ch < per; ++ch)
      for (int64_t c = 0; c < width; ++c) shapes[size_t(b * width + c)] += partial[size_t((b * per + ch) * width + c)];
  tree_sum(shapes.data(), B, width);
  shapes.resize(size_t(width));
  return shapes;
}

// Σ of f(b, l) over b in [0, rows) and l in [0, n), in double: each row b as kSumLanes interleaved
// partial sums (lane l mod kSumLanes) added in one fixed order — the adds are independent (a single
// running sum waits ~4 cycles per element) — and the rows' sums in core/tree_sum.h's tree (a row is
// a shape, or one shape's run of a channel). The same bits at any thread count and for a shard of
// the rows. Several sums at once: f returns a std::array<double, S> of its terms.
inline constexpr int64_t kSumLanes = 8;  // the pairwise combine in lane_sums is written for 8

template <size_t S, class F>
std::array<double, S> lane_sums(int64_t rows, int64_t n, F&& f) {
  static_assert(kSumLanes == 8, "lane_sums combines exactly 8 lanes");
  std::vector<std::array<double, S>> parts(size_t(std::max<int64_t>(rows, 1)), std::array<double, S>{});
  for (int64_t b = 0; b < rows; ++b) {
    std::array<std::array<double, kSumLanes>, S> acc{};
    int64_t l = 0;
    for (; l + kSumLanes <= n; l += kSumLanes)
      for (int64_t j = 0; j < kSumLanes; ++j) {
        const std::array<double, S> v = f(b, l + j);
        for (size_t s = 0; s < S; ++s) acc[s][size_t(j)] += v[s];
      }
    for (; l < n; ++l) {
      const std::array<double, S> v = f(b, l);
      for (size_t s = 0; s < S; ++s) acc[s][size_t(l % kSumLanes)] += v[s];
    }
    for (size_t s = 0; s < S; ++s) {
      const std::array<double, kSumLanes>& a = acc[s];
      parts[size_t(b)][s] = ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
    }
  }
  tree_sum(parts[0].data(), rows, int64_t(S));
  return parts[0];
}

// One BN layer as the kernels see it: its affine, running statistics, counter and mode. The
// batch_norm function on bare tensors has no counter; a BatchNorm module passes its own.
struct BnLayer {
  int64_t channels = 0;
  const float *weight = nullptr, *bias = nullptr;
  float *running_mean = nullptr, *running_var = nullptr;
  int64_t* num_batches_tracked = nullptr;  // null: not counted
  float momentum = 0.1f, eps = 1e-5f;
  bool training = false;
};

inline BnLayer bn_layer(BatchNorm& bn) {
  return {bn.channels,           bn.weight.data(), bn.bias.data(), bn.running_mean.data(), bn.running_var.data(),
          &bn.num_batches_tracked, bn.momentum,     bn.eps,         bn.is_training()};
}

// The layer's per-channel affine for this forward, v = y · scale + shift, from the batch
// statistics (training) or the running statistics (eval); mean and rstd = 1/√(var + eps) in double.
struct BnTerms {
  std::vector<double> mean, rstd;
  std::vector<float> scale, shift;
  bool training = false;
  double n = 0.0;         // values per channel (of the whole batch)
  bool sharded = false;   // training on a shard of the batch (batch_comm() of R > 1 ranks)
};

// sum() gives Σ y per channel and centred(mean) Σ (y − mean)²: the op's two passes over its values
// (n per channel), run in training only. Training: mean, biased var, ++num_batches_tracked and
//   running_mean ← (1 − m) running_mean + m mean,  running_var ← (1 − m) running_var + m var n/(n − 1).
// Sharded (batch_comm() of R > 1 ranks): both sums and n are the ranks' partials added across the
// ranks (Σ y first, then Σ (y − μ)² about the whole batch's mean μ), so mean, var, the affine and
// the running statistics are the whole batch's, with the same bits on every rank — and, the ops'
// sums being trees over shapes (channel_sums, lane_sums), the single process's bits.
template <class Sum, class Centred>
BnTerms bn_terms(const BnLayer& bn, int64_t n, Sum&& sum, Centred&& centred) {
  const int64_t C = bn.channels;
  BatchComm& comm = batch_comm();
  BnTerms t{std::vector<double>(size_t(C)), std::vector<double>(size_t(C)), std::vector<float>(size_t(C)),
            std::vector<float>(size_t(C)), bn.training, double(n), bn.training && comm.size() > 1};
  float *rm = bn.running_mean, *rv = bn.running_var;
  const float *w = bn.weight, *b = bn.bias;
  std::vector<double> var(static_cast<size_t>(C));
  if (t.training) {
    std::vector<double> s = sum();
    double count = double(n);
    if (t.sharded) {  // [Σ y | n] of the whole batch
      s.push_back(count);
      comm.sum(s.data(), C + 1);
      count = s[size_t(C)];
      t.n = count;
    }
    QLOSS_CHECK(count > 1, "batch_norm: training needs more than one value per channel");
    if (bn.num_batches_tracked) ++*bn.num_batches_tracked;
    for (int64_t c = 0; c < C; ++c) t.mean[size_t(c)] = s[size_t(c)] / count;
    std::vector<double> ss = centred(t.mean);
    if (t.sharded) comm.sum(ss.data(), C);
    for (int64_t c = 0; c < C; ++c) {
      var[size_t(c)] = ss[size_t(c)] / count;
      rm[c] = float((1.0 - bn.momentum) * rm[c] + bn.momentum * t.mean[size_t(c)]);
      rv[c] = float((1.0 - bn.momentum) * rv[c] + bn.momentum * var[size_t(c)] * count / (count - 1.0));
    }
  } else {
    for (int64_t c = 0; c < C; ++c) t.mean[size_t(c)] = rm[c], var[size_t(c)] = rv[c];
  }
  for (int64_t c = 0; c < C; ++c) {
    const double rstd = 1.0 / std::sqrt(var[size_t(c)] + double(bn.eps));
    t.rstd[size_t(c)] = rstd;
    t.scale[size_t(c)] = float(rstd * w[c]);
    t.shift[size_t(c)] = float(b[c] - t.mean[size_t(c)] * rstd * w[c]);
  }
  return t;
}

// The BN backward's per-channel coefficients, dy = k (g − mg − x̂ mgx) with k = γ rstd, mg = Σg/n
// and mgx = Σ(g x̂)/n in training (0 in eval), from sums = [Σ g | Σ g x̂] (C each; x̂ about t.mean);
// also accumulates dγ += Σ g x̂ and dβ += Σ g (either may be null).
//
// Sharded (t.sharded): the op passes its shard's sums; they are added across the ranks first, so
// mg and mgx are the whole batch's, and rank 0 alone adds the whole batch's dγ and dβ (the others
// add nothing): the gradients' sum across the ranks then gives every rank rank 0's value exactly,
// the value one process computes.
struct BnGrad {
  std::vector<double> k, mg, mgx;
};

inline BnGrad bn_grad(const BnTerms& t, const std::vector<double>& op_sums, const float* gamma, float* ggamma,
                      float* gbeta) {
  const size_t C = t.mean.size();
  std::vector<double> sums = op_sums;
  if (t.sharded) batch_comm().sum(sums.data(), int64_t(2 * C));  // the whole batch's
  if (!t.sharded || batch_comm().rank() == 0)
    for (size_t c = 0; c < C; ++c) {
      if (gbeta) gbeta[c] += float(sums[c]);
      if (ggamma) ggamma[c] += float(sums[C + c]);
    }
  BnGrad d{std::vector<double>(C), std::vector<double>(C), std::vector<double>(C)};
  for (size_t c = 0; c < C; ++c) {
    d.k[c] = double(gamma[c]) * t.rstd[c];
    d.mg[c] = t.training ? sums[c] / t.n : 0.0;
    d.mgx[c] = t.training ? sums[C + c] / t.n : 0.0;
  }
  return d;
}

// One channel's backward: dx of a value x with gradient g, k (g − mg − (x − mean) rstd mgx).
struct BnChannel {
  double mean, rstd, k, mg, mgx;
  BnChannel(const BnTerms& t, const BnGrad& d, size_t c)
      : mean(t.mean[c]), rstd(t.rstd[c]), k(d.k[c]), mg(d.mg[c]), mgx(d.mgx[c]) {}
  float dx(float g, float x) const { return float(k * (g - mg - (x - mean) * rstd * mgx)); }
};

// gx += dx for every value of (B, C, L) channel-first data with gradient g and input x: a few
// channels per thread, each value written by one thread.
inline void bn_add_input_grad(const BnTerms& t, const BnGrad& d, const float* g, const float* x, int64_t B, int64_t C,
                              int64_t L, float* gx) {
  parallel_for(C, 4, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) {
      const BnChannel ch(t, d, size_t(c));
      for (int64_t b = 0; b < B; ++b)
        for (int64_t l = 0; l < L; ++l) {
          const int64_t i = (b * C + c) * L + l;
          gx[i] += ch.dx(g[i], x[i]);
        }
    }
  });
}

}  // namespace qloss
