// atlasnet.cpp: the patch MLPs and the decoder — the patch's first layer as an op (patch_input:
// saved state, forward, backward, reference), the patch, the decoder. A patch works on all B shapes
// at once: its activations are (1, C, B M), so each layer is one matrix product with B M columns.
#include "nn/atlasnet.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/autograd.h"
#include "core/buffer.h"
#include "core/batch_comm.h"
#include "core/error.h"
#include "core/gemm.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/tree_sum.h"
#include "nn/bn_kernels.h"

namespace qloss {

PointGenCon::PointGenCon(int64_t c) : front(c, c, c / 2), hidden2(c / 2, c / 4), hidden3(c / 4, 3) {
  register_module("conv1", front.conv1);
  register_module("conv2", front.conv2);
  register_module("conv3", hidden2.conv);
  register_module("conv4", hidden3.conv);
  register_module("bn1", front.bn);
  register_module("bn2", hidden2.bn);
  register_module("bn3", hidden3.bn);
}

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

Tensor patch_input_reference(const Tensor& uv, const Tensor& z, const Conv1d& conv) {
  const int64_t B = z.size(0), L = z.size(1), P = uv.size(2), M = P / B;
  std::vector<int64_t> column(static_cast<size_t>(P));
  for (int64_t c = 0; c < P; ++c) column[size_t(c)] = c / M;
  const Tensor zrep = index_select(reshape(transpose(z, 0, 1), {1, L, B}), 2, column);  // (1, L, P)
  return conv.forward(concat({uv, zrep}, 1));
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

Tensor patch_front_reference(const Tensor& uv, const Tensor& z, const Conv1d& conv1, BatchNorm& bn,
                             const Conv1d& conv2) {
  return bn_relu_conv(patch_input(uv, z, conv1), bn, conv2, z.size(0));
}

Tensor PointGenCon::forward(const Tensor& uv, const Tensor& z) {
  const int64_t B = z.size(0);
  Tensor h = front.forward(uv, z);  // conv1 on [uv; z], bn1, ReLU, conv2   (1, c/2, B M)
  h = hidden2.forward(h, B);        // bn2, ReLU, conv3           (1, c/4, B M)
  h = hidden3.forward(h, B);        // bn3, ReLU, conv4           (1, 3, B M)
  return tanh(h);
}

AtlasNetDecoder::AtlasNetDecoder(int64_t latent_, int64_t count, int64_t m) : latent(latent_), points_per_patch(m) {
  QLOSS_CHECK(count >= 1 && m >= 1, "AtlasNet: need at least one patch and one point per patch");
  for (int64_t p = 0; p < count; ++p) {
    patches.push_back(std::make_unique<PointGenCon>(latent + 2));
    register_module(std::to_string(p), *patches.back());
  }
}

int64_t grid_rows(int64_t M) {
  int64_t rows = int64_t(std::sqrt(double(M)));
  while (M % rows) --rows;
  return rows;
}

std::vector<float> grid_uv(int64_t M) {
  const int64_t rows = grid_rows(M), cols = M / rows;
  std::vector<float> uv(size_t(2 * M));
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < cols; ++c) {
      uv[size_t(r * cols + c)] = cols > 1 ? float(c) / float(cols - 1) : 0.5f;
      uv[size_t(M + r * cols + c)] = rows > 1 ? float(r) / float(rows - 1) : 0.5f;
    }
  return uv;
}

Tensor AtlasNetDecoder::forward(const Tensor& z, Rng* uv_rng, const BatchShard& shard) {
  QLOSS_CHECK(z.rank() == 2 && z.size(1) == latent, "AtlasNet: latent of shape ", z.shape().str(), ", expected [B, ",
              latent, "]");
  const int64_t B = z.size(0), M = points_per_patch, P = B * M, count = int64_t(patches.size());
  const int64_t first = shard.global > 0 ? shard.first : 0, global = shard.global > 0 ? shard.global : B;
  QLOSS_CHECK(first >= 0 && first + B <= global, "AtlasNet: shapes [", first, ", ", first + B, ") of a batch of ",
              global);
  const std::vector<float> grid = uv_rng ? std::vector<float>() : grid_uv(M);
  // Each patch its own uv and its own copy of z (reshape copies), drawn and made here in patch
  // order; then the patches, which share nothing else: all but count mod T of them one per
  // thread, each on its thread alone (core/parallel.h runs nested loops serially), then the rest
  // over all threads. Any thread count, any split: the same bits.
  std::vector<Tensor> uvs, zs, outs(static_cast<size_t>(count));
  for (int64_t p = 0; p < count; ++p) {
    // uv (1, 2, B M): column b M + m; drawn per shape of the global batch in the order
    // u_0..u_{M-1}, v_0..v_{M-1}; shape b of the shard is shape first + b of the batch.
    std::vector<float> uv(size_t(2 * P));
    for (int64_t g = 0; g < global; ++g) {
      const int64_t b = g - first;
      for (int64_t i = 0; i < 2 * M; ++i) {
        const float value = uv_rng ? uv_rng->uniform() : grid[size_t(i)];
        if (b >= 0 && b < B) uv[size_t((i / M) * P + b * M + i % M)] = value;
      }
    }
    uvs.push_back(Tensor::from({1, 2, P}, std::move(uv)));
    zs.push_back(reshape(z, {B, latent}));
  }
  const bool apart = batch_comm().size() == 1;  // MPI ranks: their BN sums are calls in one order
  const int64_t T = threads_here(), together = apart && T > 1 ? count / T * T : 0;
  const bool grad = grad_enabled();
  auto run = [&](int64_t p) {
    NodeGroup group(apart ? int(p) : -1);  // the backward may run patches at once too
    outs[size_t(p)] = patches[size_t(p)]->forward(uvs[size_t(p)], zs[size_t(p)]);  // (1, 3, B M)
  };
  parallel_jobs(together, [&](int64_t p) {  // one thread per patch
    GradModeScope mode(grad);
    run(p);
  });
  for (int64_t p = together; p < count; ++p) run(p);  // the rest, each over all threads
  // (1, 3, patches B M), columns (patch, b, m) -> (B, patches M, 3)
  const Tensor y = permute(reshape(concat(outs, 2), {3, count, B, M}), {2, 1, 3, 0});
  return reshape(y, {B, count * M, 3});
}

}  // namespace qloss
