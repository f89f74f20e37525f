// fast/batch_norm_fused.cpp: the fast tier's BatchNorm op, batch_norm_fused — the formulas of
// nn/batchnorm.h with bn_kernels.h's sums (8 interleaved lanes per shape, then the shapes' tree,
// so a shard of the batch on an MPI rank sums exactly its part) and the ranks' sums of
// core/batch_comm.h:
//
//   y = γ (x − μ) / √(σ² + ε) + β,   dx = γ rstd (g − (Σ g + x̂ Σ g x̂) / n)
//
// Plain counterpart: batch_norm (nn/batchnorm.cpp); tests/nn/test_layers.cpp holds the two together.
#include "nn/fast/batch_norm_fused.h"

#include <array>

#include "core/autograd.h"
#include "core/error.h"
#include "core/parallel.h"
#include "nn/fast/bn_kernels.h"

namespace qloss {

// ---- batch_norm_fused: x (B, C, L) -> y (B, C, L), n = B L values per channel (nn/batchnorm.h).

// What the backward needs: the input and γ, and the forward's per-channel mean, rstd and mode.
struct BatchNormSaved {
  Tensor x, weight;
  BnTerms t;
  int64_t B, C, L;
};

// Forward: mean and var per channel (double, two passes, bn_kernels.h's lane_sums: per shape, then
// the shapes' tree; training) or the running statistics (eval), then y = x · scale + shift =
// γ (x − mean) rstd + β. One thread per channel.
static BnTerms batch_norm_forward(const float* x, int64_t B, int64_t C, int64_t L, const BnLayer& bn, float* y) {
  auto per_channel = [&](auto f) {  // Σ over (b, l) of f(value, c)
    std::vector<double> s(static_cast<size_t>(C), 0.0);
    parallel_for(C, 1, [&](int64_t c0, int64_t c1) {
      for (int64_t c = c0; c < c1; ++c)
        s[size_t(c)] = lane_sums<1>(B, L, [&](int64_t b, int64_t l) {
          return std::array<double, 1>{f(x[(b * C + c) * L + l], c)};
        })[0];
    });
    return s;
  };
  const BnTerms t = bn_terms(
      bn, B * L, [&] { return per_channel([](float v, int64_t) { return double(v); }); },
      [&](const std::vector<double>& mean) {
        return per_channel([&](float v, int64_t c) {
          const double d = v - mean[size_t(c)];
          return d * d;
        });
      });
  parallel_for(C, 1, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) {
      const float scale = t.scale[size_t(c)], shift = t.shift[size_t(c)];
      for (int64_t b = 0; b < B; ++b)
        for (int64_t l = 0; l < L; ++l) y[(b * C + c) * L + l] = x[(b * C + c) * L + l] * scale + shift;
    }
  });
  return t;
}

// Backward, with g = dL/dy and x̂ = (x − mean) rstd:
//   dβ = Σ g,   dγ = Σ g x̂,
//   dx = γ rstd (g − (Σ g + x̂ Σ g x̂) / n)   in training (mean and var depend on x),
//   dx = γ rstd g                           in eval (running statistics are constants).
// gx, gw, gb accumulate; each may be null.
static void batch_norm_backward(const BatchNormSaved& s, const float* g, float* gx, float* gw, float* gb) {
  const int64_t B = s.B, C = s.C, L = s.L;
  const float* px = s.x.data();
  std::vector<double> sums(size_t(2 * C));  // [Σ g | Σ g x̂], per shape then the tree (lane_sums)
  parallel_for(C, 1, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) {
      const double mean = s.t.mean[size_t(c)], rstd = s.t.rstd[size_t(c)];
      const std::array<double, 2> t = lane_sums<2>(B, L, [&](int64_t b, int64_t l) {
        const int64_t i = (b * C + c) * L + l;
        return std::array<double, 2>{double(g[i]), g[i] * (px[i] - mean) * rstd};
      });
      sums[size_t(c)] = t[0];
      sums[size_t(C + c)] = t[1];
    }
  });
  const BnGrad d = bn_grad(s.t, sums, s.weight.data(), gw, gb);
  if (gx) bn_add_input_grad(s.t, d, g, px, B, C, L, gx);
}

// The op: checks, forward, and a tape entry whose closure calls batch_norm_backward.
Tensor batch_norm_fused(const Tensor& x, const Tensor& weight, const Tensor& bias, const BnLayer& bn) {
  QLOSS_CHECK(x.rank() >= 2, "batch_norm_fused: input of shape ", x.shape().str(), " has no channel axis");
  const int64_t B = x.size(0), C = x.size(1), L = x.numel() / std::max<int64_t>(1, B * C), n = B * L;
  QLOSS_CHECK(weight.numel() == C && bias.numel() == C && bn.channels == C, "batch_norm_fused: input of shape ",
              x.shape().str(), " has ", C, " channels but the layer has ", weight.numel());
  // Sharded over ranks (core/batch_comm.h), one value here may be one of many: bn_terms checks the whole batch's.
  QLOSS_CHECK(!bn.training || n > 1 || batch_comm().size() > 1,
              "batch_norm: training needs more than one value per channel, input shape ", x.shape().str());
  Tensor y = empty_like_shape(x.shape());
  BatchNormSaved saved{x, weight, batch_norm_forward(x.data(), B, C, L, bn, y.data()), B, C, L};
  record(y, Op::batch_norm_fused, {x, weight, bias}, [s = std::move(saved), bias](TensorImpl& out) {
    batch_norm_backward(s, out.grad.data(), grad_or_null(s.x), grad_or_null(s.weight), grad_or_null(bias));
  });
  return y;
}



Tensor batch_norm_fused(BatchNorm& bn, const Tensor& x) { return batch_norm_fused(x, bn.weight, bn.bias, bn_layer(bn)); }

}  // namespace qloss
