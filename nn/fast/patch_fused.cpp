// fast/patch_fused.cpp: the fast tier's AtlasNet patch — its first layer on [uv; z] without
// repeating z per point (patch_input), the first two layers as one op that recomputes conv1's
// output in the backward instead of keeping it (patch_front), and the decoder's patches one per
// thread (decoder_patches_fused):
//
//   h = W [uv; z_b] + bias = W_uv uv + (W_z z_b + bias)     (W_z z once per shape, not per point)
//
// Plain counterpart: PointGenCon::forward and AtlasNetDecoder::forward in the plain tier
// (nn/atlasnet.cpp: concat(uv, z repeated), conv, BN, ReLU, one patch after the other), which
// tests/nn/test_fused.cpp holds these to.
#include "nn/fast/patch_fused.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/autograd.h"
#include "core/batch_comm.h"
#include "core/buffer.h"
#include "core/error.h"
#include "core/fast/parallel_jobs.h"
#include "core/fast/wave_sweep.h"
#include "core/gemm.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/tree_sum.h"
#include "nn/fast/bn_kernels.h"
#include "nn/fast/bn_relu_conv.h"

namespace qloss {

// ---- patch_input: uv (1, 2, P), z (B, L) -> h (1, C, P), P = B M, conv (C, L + 2, 1).

// What the backward needs: the inputs and the conv's parameters (bias may be undefined).
struct PatchInputSaved {
  Tensor uv, z, weight, bias;
  int64_t B, L, P, C, Cin, M;
};

// Forward: h (1, C, P) = W [uv; z_b] + bias for column b M + m, computed as W_uv uv + (W_z z_b +
// bias): W_z z once per shape instead of once per point (exact up to rounding; M times fewer FLOPs).
static void patch_input_forward(const PatchInputSaved& s, float* H) {
  const int64_t B = s.B, L = s.L, P = s.P, C = s.C, Cin = s.Cin, M = s.M;
  const float *W = s.weight.data(), *U = s.uv.data();
  std::vector<float> zc(size_t(B * C));  // z_b W_zᵀ (+ bias)
  // One product, a row per shape: a row's bits do not depend on the other rows (core/gemm.h), so a
  // shard of the batch gets its shapes' rows exactly (core/batch_comm.h).
  Gemm{.trans_b = true, .M = B, .N = C, .K = L, .ldb = Cin, .accumulate = false}.run(s.z.data(), W + 2, zc.data());
  const float* bias = s.bias.defined() ? s.bias.data() : nullptr;
  parallel_for(C, 16, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c)
      for (int64_t b = 0; b < B; ++b) {
        const float zb = zc[size_t(b * C + c)] + (bias ? bias[c] : 0.0f);
        for (int64_t m = b * M; m < (b + 1) * M; ++m) H[c * P + m] = W[c * Cin] * U[m] + W[c * Cin + 1] * U[P + m] + zb;
      }
  });
}

// Backward, with g = dL/dh (1, C, P); gradients accumulate and may be null:
//   dW_uv = g uvᵀ,  s_b = Σ_m g_b,  dW_z = Σ_b s_b z_bᵀ,  dz_b = W_zᵀ s_b,  dbias = Σ_b s_b,  duv = W_uvᵀ g
static void patch_input_backward(const PatchInputSaved& sv, const float* g, float* guv, float* gz, float* gw,
                                 float* gb) {
  const int64_t B = sv.B, L = sv.L, P = sv.P, C = sv.C, Cin = sv.Cin, M = sv.M;
  const float *W = sv.weight.data(), *U = sv.uv.data();
  // Per shape: Σ_m dh, Σ_m dh u, Σ_m dh v as floats, the shapes' floats then in core/tree_sum.h's
  // tree (each gradient is a tree of per-shape floats: core/batch_comm.h's shards).
  std::vector<float> s(size_t(B * C));  // s_b = Σ_m dh_b, (B, C)
  parallel_for(C, 16, [&](int64_t c0, int64_t c1) {
    std::vector<float> parts(size_t(std::max<int64_t>(B, 1) * 3));
    for (int64_t c = c0; c < c1; ++c) {
      for (int64_t bb = 0; bb < B; ++bb) {  // shape bb's points
        const float *gb_ = g + c * P + bb * M, *u = U + bb * M, *v = U + P + bb * M;
        const std::array<double, 3> t = lane_sums<3>(1, M, [&](int64_t, int64_t m) {
          const double gc = gb_[m];
          return std::array<double, 3>{gc, gc * u[m], gc * v[m]};
        });
        s[size_t(bb * C + c)] = float(t[0]);
        for (int64_t i = 0; i < 3; ++i) parts[size_t(bb * 3 + i)] = float(t[size_t(i)]);
      }
      tree_sum(parts.data(), B, 3);
      if (gw) gw[c * Cin] += parts[1], gw[c * Cin + 1] += parts[2];
      if (gb) gb[c] += parts[0];
    }
  });
  if (gw)  // dW_z = Σ_b s_b z_bᵀ, the shapes' outer products in the tree
    Gemm{.trans_a = true, .M = C, .N = L, .K = 1, .batches = B, .stride_a = C, .stride_b = L, .sum_batches = true,
         .ldc = Cin}
        .run(s.data(), sv.z.data(), gw + 2);
  if (gz) Gemm{.M = B, .N = L, .K = C, .ldb = Cin}.run(s.data(), W + 2, gz);  // a row per shape, as the forward
  if (guv)
    for (int64_t t = 0; t < 2; ++t)
      for (int64_t c = 0; c < C; ++c)
        for (int64_t m = 0; m < P; ++m) guv[t * P + m] += W[c * Cin + t] * g[c * P + m];
}

Tensor patch_input(const Tensor& uv, const Tensor& z, const Conv1d& conv) {
  const int64_t B = z.size(0), L = z.size(1), P = uv.size(2), C = conv.out_channels, Cin = conv.in_channels;
  QLOSS_CHECK(uv.rank() == 3 && uv.size(0) == 1 && uv.size(1) == 2 && z.rank() == 2 && Cin == L + 2 && P % B == 0,
              "patch_input: uv ", uv.shape().str(), " and latent ", z.shape().str(), " do not fit a conv of ", Cin,
              " input channels");
  const PatchInputSaved saved{uv, z, conv.weight, conv.bias, B, L, P, C, Cin, P / B};
  Tensor h = empty_like_shape({1, C, P});
  patch_input_forward(saved, h.data());
  std::vector<Tensor> inputs{uv, z, conv.weight};
  if (conv.bias.defined()) inputs.push_back(conv.bias);
  record(h, Op::patch_input, inputs, [s = saved](TensorImpl& out) {
    patch_input_backward(s, out.grad.data(), grad_or_null(s.uv), grad_or_null(s.z), grad_or_null(s.weight),
                         s.bias.defined() ? grad_or_null(s.bias) : nullptr);
  });
  return h;
}

// ---- patch_front: conv1 on [uv; z], then bn1 → ReLU → conv2, with h = conv1's output (1, C, P)
// recomputed in the backward (patch_input_forward: a pass and a B x C product) instead of stored.

struct PatchFrontSaved {
  PatchInputSaved input;      // uv, z, conv1
  Tensor weight, bias, gamma;  // conv2 and bn1's γ
  BnTerms t;                   // bn1 over h
  BnReluConvShape shape;
};

Tensor patch_front(const Tensor& uv, const Tensor& z, const Conv1d& conv1, BatchNorm& bn, const Conv1d& conv2) {
  const int64_t B = z.size(0), L = z.size(1), P = uv.size(2), C = conv1.out_channels, Cin = conv1.in_channels;
  QLOSS_CHECK(uv.rank() == 3 && uv.size(0) == 1 && uv.size(1) == 2 && z.rank() == 2 && Cin == L + 2 && P % B == 0 &&
                  bn.channels == C && conv2.in_channels == C,
              "patch_front: uv ", uv.shape().str(), " and latent ", z.shape().str(), " do not fit a conv of ", Cin,
              " input channels, a BN of ", bn.channels, " and a conv ", conv2.weight.shape().str());
  const int64_t Cout = conv2.out_channels;
  PatchFrontSaved saved{{uv, z, conv1.weight, conv1.bias, B, L, P, C, Cin, P / B},
                        conv2.weight, conv2.bias, bn.weight, {}, {1, C, P, Cout, B}};
  Floats h(size_t(C * P));  // patch_input_forward writes all of it
  patch_input_forward(saved.input, h.data());
  Tensor y = empty_like_shape({1, Cout, P});
  const float* bias = conv2.bias.defined() ? conv2.bias.data() : nullptr;
  saved.t = bn_relu_conv_forward(saved.shape, h.data(), bn_layer(bn), conv2.weight.data(), bias, y.data());
  std::vector<Tensor> inputs{uv, z, conv1.weight, conv2.weight, bn.weight, bn.bias};
  if (conv1.bias.defined()) inputs.push_back(conv1.bias);
  if (conv2.bias.defined()) inputs.push_back(conv2.bias);
  record(y, Op::patch_front, inputs, [s = std::move(saved), beta = bn.bias](TensorImpl& out) {
    const PatchInputSaved& in = s.input;
    Floats h(size_t(in.C * in.P));
    patch_input_forward(in, h.data());
    std::vector<float> dh(size_t(in.C * in.P), 0.0f);  // the backward accumulates into it
    bn_relu_conv_backward(s.shape, s.t, h.data(), s.weight.data(), s.gamma.data(), out.grad.data(), dh.data(),
                          grad_or_null(s.weight), s.bias.defined() ? grad_or_null(s.bias) : nullptr,
                          grad_or_null(s.gamma), grad_or_null(beta));
    patch_input_backward(in, dh.data(), grad_or_null(in.uv), grad_or_null(in.z), grad_or_null(in.weight),
                         in.bias.defined() ? grad_or_null(in.bias) : nullptr);
  });
  return y;
}

Tensor patch_fused(PointGenCon& p, const Tensor& uv, const Tensor& z) {
  const int64_t B = z.size(0);
  Tensor h = patch_front(uv, z, p.conv1, p.bn1, p.conv2);  // conv1 on [uv; z], bn1, ReLU, conv2  (1, c/2, B M)
  h = bn_relu_conv(h, p.bn2, p.conv3, B);                  // bn2, ReLU, conv3                     (1, c/4, B M)
  h = bn_relu_conv(h, p.bn3, p.conv4, B);                  // bn3, ReLU, conv4                     (1, 3, B M)
  return tanh(h);
}

// Each patch gets its own copy of z (reshape copies), so the patches share no gradient buffer:
// all but count mod T of them run one per thread, each on its thread alone (core/parallel.h runs
// nested loops serially), then the rest over all threads; in the backward, their NodeGroups run
// at once too (core/fast/wave_sweep.h). Any thread count, any split: the same bits.
std::vector<Tensor> decoder_patches_fused(AtlasNetDecoder& d, const std::vector<Tensor>& uvs, const Tensor& z) {
  const int64_t count = int64_t(d.patches.size());
  std::vector<Tensor> zs, outs(static_cast<size_t>(count));
  for (int64_t p = 0; p < count; ++p) zs.push_back(reshape(z, {z.size(0), z.size(1)}));
  const bool apart = batch_comm().size() == 1;  // MPI ranks: their BN sums are calls in one order
  const int64_t T = threads_here(), together = apart && T > 1 ? count / T * T : 0;
  const bool grad = grad_enabled();
  auto run = [&](int64_t p) {
    NodeGroup group(apart ? int(p) : -1);  // the backward may run patches at once too
    outs[size_t(p)] = patch_fused(*d.patches[size_t(p)], uvs[size_t(p)], zs[size_t(p)]);  // (1, 3, B M)
  };
  parallel_jobs(together, [&](int64_t p) {  // one thread per patch
    GradModeScope mode(grad);
    run(p);
  });
  for (int64_t p = together; p < count; ++p) run(p);  // the rest, each over all threads
  return outs;
}

}  // namespace qloss
