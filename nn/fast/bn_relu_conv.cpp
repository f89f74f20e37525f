// fast/bn_relu_conv.cpp: the fast tier's fused hidden layer of the decoder — forward and backward
// side by side (the math: bn_relu_conv.h). Plain counterpart: conv(relu(bn(x))) in nn/atlasnet.cpp.
#include "nn/fast/bn_relu_conv.h"

#include "nn/fast/layers_fused.h"

#include <array>

#include "core/autograd.h"
#include "core/buffer.h"
#include "core/gemm.h"
#include "core/ops.h"
#include "nn/fast/bn_kernels.h"

namespace qloss {

// ---- x (B, C, L) -> y (B, Cout, L) = W ReLU(BN(x)) + bias, W (Cout, C).

// What the backward needs: x (a is recomputed from it), the parameters and the BN terms.
struct BnReluConvSaved {
  Tensor x, weight, bias, gamma;
  BnTerms t;
  BnReluConvShape shape;
};

// The weight gradient's products, a sum over columns, one per shape: with runs = 1 one per b; with
// runs > 1 (B = 1) one per run of L / runs columns, in place through the leading dimension; they
// are added in core/tree_sum.h's tree. So a shape's terms never depend on which other shapes share
// the batch (data-parallel shards, core/batch_comm.h).
static Gemm per_shape(Gemm g, int64_t B, int64_t L, int64_t runs, int64_t rows_a, int64_t rows_b, int64_t rows_c) {
  if (runs == 1) {
    g.batches = B;
    g.stride_a = rows_a * L, g.stride_b = rows_b * L, g.stride_c = rows_c * L;
    return g;
  }
  const int64_t Lr = L / runs;
  g.batches = runs;
  g.stride_a = rows_a ? Lr : 0, g.stride_b = rows_b ? Lr : 0, g.stride_c = rows_c ? Lr : 0;
  g.lda = rows_a ? L : 0, g.ldb = rows_b ? L : 0, g.ldc = rows_c ? L : 0;
  return g;
}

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

// Forward: the BN terms of x (per channel, lane sums in double; one thread per channel), then
// a = ReLU(BN(x)) and y = W a_b + bias per shape b. a is dropped: only x is kept.
// A product W · X_b over each shape's L columns (X_b: rows_b rows, Y_b: rows_c rows), with W shared:
// one per shape, or one over all columns when B = 1 — the runs' columns as one matrix, since an
// element's bits do not depend on which columns share its product (core/gemm.h).
static Gemm columns(Gemm g, int64_t B, int64_t L, int64_t rows_b, int64_t rows_c) {
  g.batches = B;
  g.stride_b = rows_b * L, g.stride_c = rows_c * L;
  return g;
}

BnTerms bn_relu_conv_forward(const BnReluConvShape& shape, const float* x, const BnLayer& bn, const float* W,
                             const float* bias, float* y) {
  const int64_t B = shape.B, C = shape.C, L = shape.L, Cout = shape.Cout, runs = shape.runs, Lr = L / runs;
  auto per_channel = [&](auto f) {  // Σ over (b, l) of f(value, c), per shape; one thread per channel
    std::vector<double> s(static_cast<size_t>(C), 0.0);
    parallel_for(C, 4, [&](int64_t c0, int64_t c1) {
      for (int64_t c = c0; c < c1; ++c)
        s[size_t(c)] = lane_sums<1>(B * runs, Lr, [&](int64_t j, int64_t l) {
          return std::array<double, 1>{f(x[((j / runs) * C + c) * L + (j % runs) * Lr + l], c)};
        })[0];
    });
    return s;
  };
  BnTerms t = bn_terms(
      bn, B * L, [&] { return per_channel([](float v, int64_t) { return double(v); }); },
      [&](const std::vector<double>& mean) {
        return per_channel([&](float v, int64_t c) {
          const double d = double(v) - mean[size_t(c)];
          return d * d;
        });
      });
  Floats a(size_t(B * C * L));  // activate writes all of it
  activate(x, t, B, C, L, a.data());
  columns({.M = Cout, .N = L, .K = C, .accumulate = false}, B, L, C, Cout).run(W, a.data(), y);
  if (bias) add_channel_bias(y, bias, B, Cout, L);
  return t;
}

// Backward, with g = dL/dy and a = ReLU(BN(x)) recomputed:
//   dW = Σ_b g_b a_bᵀ,  dbias = Σ g,  dz = (Wᵀ g) · [a > 0],
//   dγ = Σ dz x̂,  dβ = Σ dz,  dx = γ rstd (dz − Σdz/n − x̂ Σ(dz x̂)/n)   (eval: dx = γ rstd dz).
// Every gradient pointer accumulates and may be null.
void bn_relu_conv_backward(const BnReluConvShape& s, const BnTerms& t, const float* X, const float* W,
                           const float* gamma, const float* g, float* gx, float* gw, float* gbias, float* ggamma,
                           float* gbeta) {
  const int64_t B = s.B, C = s.C, L = s.L, Cout = s.Cout, runs = s.runs, Lr = L / runs;
  Floats a(size_t(B * C * L));  // activate writes all of it
  activate(X, t, B, C, L, a.data());
  if (gw) {  // the shapes' products in the tree
    Gemm d = per_shape({.trans_b = true, .M = Cout, .N = C, .K = Lr}, B, L, runs, Cout, C, 0);
    d.sum_batches = true;
    d.run(g, a.data(), gw);
  }
  if (gbias) add_channel_sums(g, gbias, B, Cout, L, runs);
  if (!gx && !ggamma && !gbeta) return;
  // dz = (Wᵀ g) · [a > 0] in its own buffer, masked in the pass that sums [Σ dz | Σ dz x̂].
  Floats dz(size_t(B * C * L));  // the product writes all of it
  columns({.trans_a = true, .M = C, .N = L, .K = Cout, .accumulate = false}, B, L, Cout, C).run(W, g, dz.data());
  std::vector<double> sums(size_t(2 * C), 0.0);
  parallel_for(C, 4, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) {
      const double mean = t.mean[size_t(c)], rstd = t.rstd[size_t(c)];
      const std::array<double, 2> sc = lane_sums<2>(B * runs, Lr, [&](int64_t j, int64_t l) {
        const size_t i = size_t(((j / runs) * C + c) * L + (j % runs) * Lr + l);
        const float d = a[i] > 0.0f ? dz[i] : 0.0f;  // ReLU's gradient, written back for gx below
        dz[i] = d;
        return std::array<double, 2>{double(d), double(d) * ((X[i] - mean) * rstd)};
      });
      sums[size_t(c)] = sc[0];
      sums[size_t(C + c)] = sc[1];
    }
  });
  const BnGrad d = bn_grad(t, sums, gamma, ggamma, gbeta);
  if (gx) bn_add_input_grad(t, d, dz.data(), X, B, C, L, gx);
}

Tensor bn_relu_conv(const Tensor& x, BatchNorm& bn, const Conv1d& conv, int64_t runs) {
  QLOSS_CHECK(x.rank() == 3 && x.size(1) == bn.channels && conv.in_channels == bn.channels, "bn_relu_conv: input ",
              x.shape().str(), " for a BN of ", bn.channels, " channels and a conv ", conv.weight.shape().str());
  const int64_t B = x.size(0), C = x.size(1), L = x.size(2), Cout = conv.out_channels;
  QLOSS_CHECK(runs >= 1 && L % runs == 0 && (runs == 1 || B == 1), "bn_relu_conv: ", runs,
              " runs per row do not fit an input of shape ", x.shape().str());
  Tensor y = empty_like_shape({B, Cout, L});
  const float* bias = conv.bias.defined() ? conv.bias.data() : nullptr;
  BnReluConvSaved saved{x, conv.weight, conv.bias, bn.weight, {}, {B, C, L, Cout, runs}};
  saved.t = bn_relu_conv_forward(saved.shape, x.data(), bn_layer(bn), conv.weight.data(), bias, y.data());
  std::vector<Tensor> inputs{x, conv.weight, bn.weight, bn.bias};
  if (conv.bias.defined()) inputs.push_back(conv.bias);
  record(y, Op::bn_relu_conv, inputs, [s = std::move(saved), beta = bn.bias](TensorImpl& out) {
    bn_relu_conv_backward(s.shape, s.t, s.x.data(), s.weight.data(), s.gamma.data(), out.grad.data(),
                          grad_or_null(s.x), grad_or_null(s.weight), s.bias.defined() ? grad_or_null(s.bias) : nullptr,
                          grad_or_null(s.gamma), grad_or_null(beta));
  });
  return y;
}


}  // namespace qloss
