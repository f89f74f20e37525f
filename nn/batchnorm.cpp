// batchnorm.cpp: the batch_norm op — forward, backward and the reference composed from core ops,
// side by side — and the BatchNorm modules. The arithmetic it shares with the fused ops is in
// bn_kernels.h.
#include "nn/batchnorm.h"

#include <array>

#include "core/autograd.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "nn/bn_kernels.h"

namespace qloss {

// ---- batch_norm: x (B, C, L) -> y (B, C, L), n = B L values per channel (see batchnorm.h).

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
static Tensor batch_norm_op(const Tensor& x, const Tensor& weight, const Tensor& bias, const BnLayer& bn) {
  QLOSS_CHECK(x.rank() >= 2, "batch_norm: input of shape ", x.shape().str(), " has no channel axis");
  const int64_t B = x.size(0), C = x.size(1), L = x.numel() / std::max<int64_t>(1, B * C), n = B * L;
  QLOSS_CHECK(weight.numel() == C && bias.numel() == C && bn.channels == C, "batch_norm: input of shape ",
              x.shape().str(), " has ", C, " channels but the layer has ", weight.numel());
  // Sharded over ranks (core/batch_comm.h), one value here may be one of many: bn_terms checks the whole batch's.
  QLOSS_CHECK(!bn.training || n > 1 || batch_comm().size() > 1,
              "batch_norm: training needs more than one value per channel, input shape ", x.shape().str());
  Tensor y = empty_like_shape(x.shape());
  BatchNormSaved saved{x, weight, batch_norm_forward(x.data(), B, C, L, bn, y.data()), B, C, L};
  record(y, Op::batch_norm, {x, weight, bias}, [s = std::move(saved), bias](TensorImpl& out) {
    batch_norm_backward(s, out.grad.data(), grad_or_null(s.x), grad_or_null(s.weight), grad_or_null(bias));
  });
  return y;
}

Tensor batch_norm(const Tensor& x, const Tensor& weight, const Tensor& bias, Tensor& running_mean,
                  Tensor& running_var, bool training, float momentum, float eps) {
  QLOSS_CHECK(running_mean.numel() == weight.numel() && running_var.numel() == weight.numel(),
              "batch_norm: running statistics of ", running_mean.numel(), " and ", running_var.numel(),
              " values for a layer of ", weight.numel(), " channels");
  const BnLayer bn{weight.numel(), weight.data(),  bias.data(), running_mean.data(), running_var.data(), nullptr,
                   momentum,       eps,            training};
  return batch_norm_op(x, weight, bias, bn);
}

// Composed from core ops: mean, sub, square, sqrt, div, mul, add over (B, C, L) with (1, C, 1)
// statistics — the batch's (training) or the running ones (eval). Updates nothing.
Tensor batch_norm_reference(const Tensor& x, const Tensor& weight, const Tensor& bias, const Tensor& running_mean,
                            const Tensor& running_var, bool training, float eps) {
  const int64_t B = x.size(0), C = x.size(1), L = x.numel() / (B * C);
  const Tensor x3 = reshape(x, {B, C, L});
  const Tensor mu = training ? mean(mean(x3, 2, true), 0, true) : reshape(running_mean, {1, C, 1});  // (1, C, 1)
  const Tensor d = sub(x3, mu);
  const Tensor var = training ? mean(mean(square(d), 2, true), 0, true) : reshape(running_var, {1, C, 1});  // biased
  Tensor y = div(d, sqrt(add_scalar(var, eps)));
  y = add(mul(y, reshape(weight, {C, 1})), reshape(bias, {C, 1}));
  return reshape(y, x.shape().vec());
}

BatchNorm::BatchNorm(int64_t c, int rank, float eps_, float momentum_)
    : channels(c), spatial_rank(rank), eps(eps_), momentum(momentum_) {
  weight = register_parameter("weight", Tensor::full({c}, 1.0f));
  bias = register_parameter("bias", Tensor::zeros({c}));
  running_mean = register_buffer("running_mean", Tensor::zeros({c}));
  running_var = register_buffer("running_var", Tensor::full({c}, 1.0f));
  register_counter("num_batches_tracked", &num_batches_tracked);
}

void BatchNorm::reset_parameters(Rng&) {
  std::fill(weight.values().begin(), weight.values().end(), 1.0f);
  std::fill(bias.values().begin(), bias.values().end(), 0.0f);
  std::fill(running_mean.values().begin(), running_mean.values().end(), 0.0f);
  std::fill(running_var.values().begin(), running_var.values().end(), 1.0f);
  num_batches_tracked = 0;
}

Tensor BatchNorm::forward(const Tensor& x) {
  const bool ok = spatial_rank == 2 ? x.rank() == 4 : (x.rank() == 2 || x.rank() == 3);
  QLOSS_CHECK(ok, spatial_rank == 2 ? "BatchNorm2d expects (B, C, H, W)" : "BatchNorm1d expects (B, C) or (B, C, L)",
              ", got shape ", x.shape().str());
  return batch_norm_op(x, weight, bias, bn_layer(*this));
}

}  // namespace qloss
