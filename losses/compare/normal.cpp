// normal.cpp: the fused normal error with its backward.
#include "losses/compare/normal.h"

#include <cmath>

#include "core/autograd.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/parallel.h"

namespace qloss {

static constexpr double kMinLength = 1e-12;

Tensor normal_error(const Tensor& S, const Tensor& X, const Tensor& normals, const std::vector<MeshTopology>& meshes) {
  QLOSS_CHECK(S.rank() == 3 && S.size(2) == 3, "normal loss: points of shape ", S.shape().str(),
              ", expected [B, N, 3]");
  const int64_t B = S.size(0), N = S.size(1);
  check_point_tensor(X, B, N, 3, "normal loss: input vertices");
  check_point_tensor(normals, B, N, 3, "normal loss: normals");
  check_topology(meshes, B, N, "normal loss");
  // One pass computes both the error and ∂e/∂s (it costs the same), kept for the backward.
  Tensor e = empty_like_shape({B, N});
  std::vector<float> de(size_t(B * N * 3));
  const float *s = S.data(), *x = X.data(), *nn = normals.data();
  parallel_for(B * N, 1024, [&](int64_t begin, int64_t end) {
    for (int64_t bt = begin; bt < end; ++bt) {
      const int64_t b = bt / N, t = bt % N;
      const MeshTopology& m = meshes[size_t(b)];
      const double n[3] = {nn[bt * 3], nn[bt * 3 + 1], nn[bt * 3 + 2]};
      double acc = 0.0, d[3] = {0.0, 0.0, 0.0};
      for (int32_t k = m.ring_start[size_t(t)]; k < m.ring_start[size_t(t) + 1]; ++k) {
        const float* xj = x + (b * N + m.ring[size_t(k)]) * 3;
        const double u[3] = {double(s[bt * 3]) - xj[0], double(s[bt * 3 + 1]) - xj[1], double(s[bt * 3 + 2]) - xj[2]};
        const double len = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        if (len < kMinLength) continue;
        const double c = (u[0] * n[0] + u[1] * n[1] + u[2] * n[2]) / len;
        acc += std::abs(c);
        const double sign = c > 0.0 ? 1.0 : (c < 0.0 ? -1.0 : 0.0);
        for (int i = 0; i < 3; ++i) d[i] += sign * (n[i] - c * u[i] / len) / len;
      }
      e.data()[bt] = float(acc);
      for (int i = 0; i < 3; ++i) de[size_t(bt * 3 + i)] = float(d[i]);
    }
  });
  record(e, Op::normal_error, {S}, [S, de = std::move(de)](TensorImpl& out) {
    float* gs = grad_or_null(S);
    const float* g = out.grad.data();
    parallel_for(int64_t(out.grad.size()), 4096, [&](int64_t begin, int64_t end) {
      for (int64_t t = begin; t < end; ++t)
        for (int k = 0; k < 3; ++k) gs[t * 3 + k] += g[t] * de[size_t(t * 3 + k)];
    });
  });
  return e;
}

Tensor normal_loss(const Tensor& S, const Tensor& X, const Tensor& normals, const std::vector<MeshTopology>& meshes,
                   Reduction reduction) {
  return reduce_points(normal_error(S, X, normals, meshes), reduction);
}

}  // namespace qloss
