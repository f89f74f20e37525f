// surface.cpp: minimum point-to-triangle distance over a vertex's incident faces, with backward.
#include "losses/compare/surface.h"

#include <limits>

#include "core/autograd.h"
#include "core/error.h"
#include "core/parallel.h"
#include "geometry/point_triangle.h"

namespace qloss {

Tensor surface_error(const Tensor& S, const Tensor& X, const std::vector<MeshTopology>& meshes) {
  QLOSS_CHECK(S.rank() == 3 && S.size(2) == 3, "surface loss: points of shape ", S.shape().str(),
              ", expected [B, N, 3]");
  const int64_t B = S.size(0), N = S.size(1);
  check_point_tensor(X, B, N, 3, "surface loss: input vertices");
  check_topology(meshes, B, N, "surface loss");
  Tensor e = empty_like_shape({B, N});
  std::vector<float> closest(size_t(B * N * 3));
  const float *s = S.data(), *x = X.data();
  parallel_for(B * N, 1024, [&](int64_t begin, int64_t end) {
    for (int64_t bt = begin; bt < end; ++bt) {
      const int64_t b = bt / N, t = bt % N;
      const MeshTopology& m = meshes[size_t(b)];
      const float* xb = x + b * N * 3;
      auto corner = [&](int32_t v) { return Eigen::RowVector3d(xb[v * 3], xb[v * 3 + 1], xb[v * 3 + 2]); };
      const Eigen::RowVector3d p(s[bt * 3], s[bt * 3 + 1], s[bt * 3 + 2]);
      TrianglePoint best{p, std::numeric_limits<double>::infinity()};
      for (int32_t k = m.face_start[size_t(t)]; k < m.face_start[size_t(t) + 1]; ++k) {
        const int32_t* f = &m.faces[size_t(m.face_ids[size_t(k)]) * 3];
        const TrianglePoint c = point_triangle_closest(p, corner(f[0]), corner(f[1]), corner(f[2]));
        if (c.sq_distance < best.sq_distance) best = c;
      }
      e.data()[bt] = float(best.sq_distance);
      for (int k = 0; k < 3; ++k) closest[size_t(bt * 3 + k)] = float(best.point[k]);
    }
  });
  record(e, Op::surface_error, {S}, [S, closest = std::move(closest)](TensorImpl& out) {
    float* gs = grad_or_null(S);
    const float *g = out.grad.data(), *s = S.data();
    parallel_for(int64_t(out.grad.size()), 4096, [&](int64_t begin, int64_t end) {
      for (int64_t t = begin; t < end; ++t)
        for (int k = 0; k < 3; ++k) gs[t * 3 + k] += 2.0f * g[t] * (s[t * 3 + k] - closest[size_t(t * 3 + k)]);
    });
  });
  return e;
}

Tensor surface_loss(const Tensor& S, const Tensor& X, const std::vector<MeshTopology>& meshes, Reduction reduction) {
  return reduce_points(surface_error(S, X, meshes), reduction);
}

}  // namespace qloss
