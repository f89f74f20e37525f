// quadric.cpp: the fused quadric error vᵀ Q v, forward with backward.
#include "losses/quadric.h"

#include "core/autograd.h"
#include "core/error.h"
#include "core/parallel.h"

namespace qloss {

Tensor quadric_error(const Tensor& S, const Tensor& Q) {
  QLOSS_CHECK(S.rank() == 3 && S.size(2) == 3, "quadric loss: points of shape ", S.shape().str(),
              ", expected [B, N, 3]");
  check_point_tensor(Q, S.size(0), S.size(1), 16, "quadric loss: Q");
  QLOSS_CHECK(!Q.requires_grad(), "quadric loss: Q is data and has no gradient here");
  const int64_t B = S.size(0), N = S.size(1);
  Tensor e = empty_like_shape({B, N});
  const float *s = S.data(), *q = Q.data();
  float* pe = e.data();
  parallel_for(B * N, 4096, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) {
      const double v[4] = {s[t * 3], s[t * 3 + 1], s[t * 3 + 2], 1.0};
      const float* Qt = q + t * 16;
      double acc = 0.0;
      for (int a = 0; a < 4; ++a)
        for (int c = 0; c < 4; ++c) acc += v[a] * double(Qt[a * 4 + c]) * v[c];
      pe[t] = float(acc);
    }
  });
  record(e, Op::quadric_error, {S, Q}, [S, Q](TensorImpl& out) {
    float* gs = grad_or_null(S);
    const float *g = out.grad.data(), *s = S.data(), *q = Q.data();
    parallel_for(int64_t(out.grad.size()), 4096, [&](int64_t begin, int64_t end) {
      for (int64_t t = begin; t < end; ++t) {
        const double v[4] = {s[t * 3], s[t * 3 + 1], s[t * 3 + 2], 1.0};
        const float* Qt = q + t * 16;
        for (int k = 0; k < 3; ++k) {
          double d = 0.0;
          for (int c = 0; c < 4; ++c) d += (double(Qt[k * 4 + c]) + double(Qt[c * 4 + k])) * v[c];
          gs[t * 3 + k] += float(g[t] * d);
        }
      }
    });
  });
  return e;
}

Tensor quadric_loss(const Tensor& S, const Tensor& Q, Reduction reduction) {
  return reduce_points(quadric_error(S, Q), reduction);
}

}  // namespace qloss
