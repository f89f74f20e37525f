// batchnorm.cpp: the batch_norm op — its forward and its derivative rule side by side, in plain
// loops — and the BatchNorm modules, which call it (or, in the fast tier, batch_norm_fused,
// nn/fast/batch_norm_fused.h).
#include "nn/batchnorm.h"

#include <cmath>
#include <vector>

#include "core/autograd.h"
#include "core/error.h"
#include "core/kernels.h"
#include "core/parallel.h"
#include "nn/fast/batch_norm_fused.h"

namespace qloss {

// ---- batch_norm: x (B, C, L) -> y (B, C, L), statistics per channel c over its n = B L values.
//
// Forward, for each channel (one thread per channel; sums in double, in order):
//   training: μ = Σ x / n,  σ² = Σ (x − μ)² / n  (biased), and the running statistics move:
//             running_mean ← (1 − m) running_mean + m μ,
//             running_var  ← (1 − m) running_var  + m σ² n / (n − 1)   (unbiased, as PyTorch)
//   eval:     μ, σ² = running_mean, running_var
//   x̂ = (x − μ) / √(σ² + ε),   y = γ x̂ + β
// Backward, with g = ∂L/∂y:
//   ∂β = Σ g,  ∂γ = Σ g x̂,
//   ∂x = γ / √(σ² + ε) · (g − (Σ g + x̂ Σ g x̂) / n)   in training (μ and σ² depend on x),
//   ∂x = γ / √(σ² + ε) · g                          in eval.
Tensor batch_norm(const Tensor& x, const Tensor& weight, const Tensor& bias, Tensor& running_mean,
                  Tensor& running_var, bool training, float momentum, float eps) {
  QLOSS_CHECK(x.rank() >= 2, "batch_norm: input of shape ", x.shape().str(), " has no channel axis");
  const int64_t B = x.size(0), C = x.size(1), L = x.numel() / std::max<int64_t>(1, B * C), n = B * L;
  QLOSS_CHECK(weight.numel() == C && bias.numel() == C && running_mean.numel() == C && running_var.numel() == C,
              "batch_norm: input of shape ", x.shape().str(), " has ", C, " channels but the layer has ", weight.numel());
  QLOSS_CHECK(!training || n > 1, "batch_norm: training needs more than one value per channel, input shape ",
              x.shape().str());
  auto at = [=](int64_t b, int64_t c, int64_t l) { return (b * C + c) * L + l; };
  Tensor y = empty_like_shape(x.shape()), xhat = empty_like_shape(x.shape());
  std::vector<float> rstd(static_cast<size_t>(C));  // 1 / √(σ² + ε), for the backward
  const float *px = x.data(), *gamma = weight.data(), *beta = bias.data();
  float *py = y.data(), *ph = xhat.data(), *rm = running_mean.data(), *rv = running_var.data();
  parallel_for(C, 1, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) {
      double mu = rm[c], var = rv[c];
      if (training) {
        double sum = 0.0, centred = 0.0;
        for (int64_t b = 0; b < B; ++b)
          for (int64_t l = 0; l < L; ++l) sum += px[at(b, c, l)];
        mu = sum / double(n);
        for (int64_t b = 0; b < B; ++b)
          for (int64_t l = 0; l < L; ++l) centred += (px[at(b, c, l)] - mu) * (px[at(b, c, l)] - mu);
        var = centred / double(n);
        rm[c] = float((1.0 - momentum) * rm[c] + momentum * mu);
        rv[c] = float((1.0 - momentum) * rv[c] + momentum * var * double(n) / double(n - 1));
      }
      rstd[size_t(c)] = float(1.0 / std::sqrt(var + double(eps)));
      for (int64_t b = 0; b < B; ++b)
        for (int64_t l = 0; l < L; ++l) {
          const int64_t i = at(b, c, l);
          ph[i] = float((px[i] - mu) * rstd[size_t(c)]);
          py[i] = gamma[c] * ph[i] + beta[c];
        }
    }
  });
  record(y, Op::batch_norm, {x, weight, bias}, [=](TensorImpl& out) {
    const float* g = out.grad.data();
    const float* h = xhat.data();
    float *gx = grad_or_null(x), *gw = grad_or_null(weight), *gb = grad_or_null(bias);
    parallel_for(C, 1, [&](int64_t c0, int64_t c1) {
      for (int64_t c = c0; c < c1; ++c) {
        double sum_g = 0.0, sum_gh = 0.0;
        for (int64_t b = 0; b < B; ++b)
          for (int64_t l = 0; l < L; ++l) sum_g += g[at(b, c, l)], sum_gh += double(g[at(b, c, l)]) * h[at(b, c, l)];
        if (gb) gb[c] += float(sum_g);
        if (gw) gw[c] += float(sum_gh);
        if (!gx) continue;
        const double scale = double(weight.data()[c]) * rstd[size_t(c)];
        for (int64_t b = 0; b < B; ++b)
          for (int64_t l = 0; l < L; ++l) {
            const int64_t i = at(b, c, l);
            const double d = training ? g[i] - (sum_g + h[i] * sum_gh) / double(n) : g[i];
            gx[i] += float(scale * d);
          }
      }
    });
  });
  return y;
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
  if (!plain_kernels()) return batch_norm_fused(*this, x);  // counts num_batches_tracked itself
  if (is_training()) ++num_batches_tracked;
  return batch_norm(x, weight, bias, running_mean, running_var, is_training(), momentum, eps);
}

}  // namespace qloss
