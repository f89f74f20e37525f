// batchnorm.cpp: the fused batch_norm op, forward next to backward, and the BatchNorm modules.
#include "nn/batchnorm.h"

#include <cmath>

#include "core/autograd.h"
#include "core/error.h"
#include "core/parallel.h"

namespace qloss {

// Per-channel statistics (double) computed in the forward and reused by the backward.
struct ChannelStats {
  std::vector<double> mean, rstd;  // rstd = 1 / sqrt(var + eps)
};

// Forward:  xhat = (x − mean) rstd,  y = γ xhat + β.
// Backward, with n values per channel and g = dL/dy:
//   dβ = Σ g,   dγ = Σ g xhat,
//   dx = γ rstd (g − (Σ g + xhat Σ g xhat) / n)   in training (mean and var depend on x),
//   dx = γ rstd g                                 in eval (running statistics are constants).
Tensor batch_norm(const Tensor& x, const Tensor& weight, const Tensor& bias, Tensor& running_mean,
                  Tensor& running_var, bool training, float momentum, float eps) {
  QLOSS_CHECK(x.rank() >= 2, "batch_norm: input of shape ", x.shape().str(), " has no channel axis");
  const int64_t B = x.size(0), C = x.size(1), L = x.numel() / std::max<int64_t>(1, B * C), n = B * L;
  QLOSS_CHECK(weight.numel() == C && bias.numel() == C && running_mean.numel() == C && running_var.numel() == C,
              "batch_norm: input of shape ", x.shape().str(), " has ", C, " channels but the layer has ",
              weight.numel());
  QLOSS_CHECK(!training || n > 1, "batch_norm: training needs more than one value per channel, input shape ",
              x.shape().str());

  ChannelStats st{std::vector<double>(size_t(C)), std::vector<double>(size_t(C))};
  Tensor y = empty_like_shape(x.shape());
  const float *px = x.data(), *pw = weight.data(), *pb = bias.data();
  float *py = y.data(), *rm = running_mean.data(), *rv = running_var.data();
  parallel_for(C, 1, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) {
      double mean = rm[c], var = rv[c];
      if (training) {
        double s = 0.0, ss = 0.0;
        for (int64_t b = 0; b < B; ++b)
          for (int64_t l = 0; l < L; ++l) s += px[(b * C + c) * L + l];
        mean = s / double(n);
        for (int64_t b = 0; b < B; ++b)
          for (int64_t l = 0; l < L; ++l) {
            const double d = px[(b * C + c) * L + l] - mean;
            ss += d * d;
          }
        var = ss / double(n);
        rm[c] = float((1.0 - momentum) * rm[c] + momentum * mean);
        rv[c] = float((1.0 - momentum) * rv[c] + momentum * var * double(n) / double(n - 1));
      }
      const double rstd = 1.0 / std::sqrt(var + double(eps));
      st.mean[size_t(c)] = mean;
      st.rstd[size_t(c)] = rstd;
      const float scale = float(rstd * pw[c]), shift = float(pb[c] - mean * rstd * pw[c]);
      for (int64_t b = 0; b < B; ++b)
        for (int64_t l = 0; l < L; ++l) py[(b * C + c) * L + l] = px[(b * C + c) * L + l] * scale + shift;
    }
  });

  record(y, "batch_norm", {x, weight, bias}, [x, weight, bias, st, training, B, C, L, n](TensorImpl& out) {
    const float *g = out.grad.data(), *px = x.data(), *pw = weight.data();
    float *gx = grad_or_null(x), *gw = grad_or_null(weight), *gb = grad_or_null(bias);
    parallel_for(C, 1, [&](int64_t c0, int64_t c1) {
      for (int64_t c = c0; c < c1; ++c) {
        const double mean = st.mean[size_t(c)], rstd = st.rstd[size_t(c)];
        double sg = 0.0, sgx = 0.0;
        for (int64_t b = 0; b < B; ++b)
          for (int64_t l = 0; l < L; ++l) {
            const int64_t i = (b * C + c) * L + l;
            sg += g[i];
            sgx += g[i] * (px[i] - mean) * rstd;
          }
        if (gb) gb[c] += float(sg);
        if (gw) gw[c] += float(sgx);
        if (!gx) continue;
        const double k = pw[c] * rstd, mg = training ? sg / double(n) : 0.0, mgx = training ? sgx / double(n) : 0.0;
        for (int64_t b = 0; b < B; ++b)
          for (int64_t l = 0; l < L; ++l) {
            const int64_t i = (b * C + c) * L + l;
            gx[i] += float(k * (g[i] - mg - (px[i] - mean) * rstd * mgx));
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
  if (is_training()) ++num_batches_tracked;
  return batch_norm(x, weight, bias, running_mean, running_var, is_training(), momentum, eps);
}

}  // namespace qloss
