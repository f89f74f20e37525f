// bn_relu_conv.cpp: the fused hidden layer of the decoder (see bn_relu_conv.h).
#include "nn/bn_relu_conv.h"

#include <array>
#include <memory>

#include "core/gemm.h"
#include "nn/bn_kernels.h"

namespace qloss {

// a = ReLU(x · scale + shift) per channel, (B, C, L) — the forward's and the backward's.
static void activate(const float* x, const BnTerms& t, int64_t B, int64_t C, int64_t L, float* a) {
  parallel_for(B * C, 4, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const float scale = t.scale[size_t(r % C)], shift = t.shift[size_t(r % C)];
      const float* xr = x + r * L;
      float* ar = a + r * L;
      for (int64_t l = 0; l < L; ++l) {
        const float v = xr[l] * scale + shift;
        ar[l] = v > 0.0f ? v : 0.0f;
      }
    }
  });
}

Tensor bn_relu_conv(const Tensor& x, BatchNorm& bn, const Conv1d& conv) {
  QLOSS_CHECK(x.rank() == 3 && x.size(1) == bn.channels && conv.in_channels == bn.channels, "bn_relu_conv: input ",
              x.shape().str(), " for a BN of ", bn.channels, " channels and a conv ", conv.weight.shape().str());
  const int64_t B = x.size(0), C = x.size(1), L = x.size(2), Cout = conv.out_channels;
  const float* X = x.data();
  // Per channel c, Σ over (b, l) of f(x) (lane_sums): one thread per channel.
  auto per_channel = [&](auto f) {
    std::vector<double> s(static_cast<size_t>(C), 0.0);
    parallel_for(C, 4, [&](int64_t c0, int64_t c1) {
      for (int64_t c = c0; c < c1; ++c)
        s[size_t(c)] = lane_sums<1>(B, L, [&](int64_t b, int64_t l) {
          return std::array<double, 1>{f(X[(b * C + c) * L + l], c)};
        })[0];
    });
    return s;
  };
  const BnTerms t = bn_terms(
      bn, B * L, [&] { return per_channel([](float v, int64_t) { return double(v); }); },
      [&](const std::vector<double>& mean) {
        return per_channel([&](float v, int64_t c) {
          const double d = double(v) - mean[size_t(c)];
          return d * d;
        });
      });

  std::vector<float> a(size_t(B * C * L));
  activate(X, t, B, C, L, a.data());
  Tensor y = empty_like_shape({B, Cout, L});
  Gemm{.M = Cout, .N = L, .K = C, .batches = B, .stride_b = C * L, .stride_c = Cout * L, .accumulate = false}.run(
      conv.weight.data(), a.data(), y.data());
  if (conv.bias.defined()) add_channel_bias(y.data(), conv.bias.data(), B, Cout, L);

  const Tensor weight = conv.weight, bias = conv.bias, gamma = bn.weight, beta = bn.bias;
  std::vector<Tensor> inputs{x, weight, gamma, beta};
  if (bias.defined()) inputs.push_back(bias);
  record(y, "bn_relu_conv", inputs, [x, weight, bias, gamma, beta, t, B, C, L, Cout](TensorImpl& out) {
    const float *g = out.grad.data(), *X = x.data();
    std::vector<float> a(size_t(B * C * L));
    activate(X, t, B, C, L, a.data());
    if (float* gw = grad_or_null(weight))  // dW = Σ_b dy_b a_bᵀ
      Gemm{.trans_b = true, .M = Cout, .N = C, .K = L, .batches = B, .stride_a = Cout * L, .stride_b = C * L,
           .sum_batches = true}
          .run(g, a.data(), gw);
    if (float* gb = bias.defined() ? grad_or_null(bias) : nullptr) add_channel_sums(g, gb, B, Cout, L);
    float* gx = grad_or_null(x);
    float *ggamma = grad_or_null(gamma), *gbeta = grad_or_null(beta);
    if (!gx && !ggamma && !gbeta) return;
    // dz = (Wᵀ dy) · [a > 0], reusing a's buffer; then BN's backward per channel.
    std::vector<float> dz(size_t(B * C * L));
    Gemm{.trans_a = true, .M = C, .N = L, .K = Cout, .batches = B, .stride_b = Cout * L, .stride_c = C * L,
         .accumulate = false}
        .run(weight.data(), g, dz.data());
    std::vector<double> sums(size_t(2 * C), 0.0);
    parallel_for(C, 4, [&](int64_t c0, int64_t c1) {
      for (int64_t c = c0; c < c1; ++c) {
        const double mean = t.mean[size_t(c)], rstd = t.rstd[size_t(c)];
        const std::array<double, 2> s = lane_sums<2>(B, L, [&](int64_t b, int64_t l) {
          const size_t i = size_t((b * C + c) * L + l);
          const float d = a[i] > 0.0f ? dz[i] : 0.0f;  // ReLU's gradient, written back for gx below
          dz[i] = d;
          return std::array<double, 2>{double(d), double(d) * ((X[i] - mean) * rstd)};
        });
        sums[size_t(c)] = s[0];
        sums[size_t(C + c)] = s[1];
      }
    });
    const BnGrad bg = bn_grad(t, sums, gamma, ggamma, gbeta);
    if (!gx) return;
    parallel_for(C, 4, [&](int64_t c0, int64_t c1) {
      for (int64_t c = c0; c < c1; ++c) {
        const size_t cc = size_t(c);
        for (int64_t b = 0; b < B; ++b)
          for (int64_t l = 0; l < L; ++l) {
            const int64_t i = (b * C + c) * L + l;
            gx[i] += float(bg.k[cc] * (dz[size_t(i)] - bg.mg[cc] - (X[i] - t.mean[cc]) * t.rstd[cc] * bg.mgx[cc]));
          }
      }
    });
  });
  return y;
}

}  // namespace qloss
