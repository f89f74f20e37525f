// batch.cpp: packing meshes into tensors; quadrics and normals from geometry/.
#include "tools/train/batch.h"

#include "core/error.h"
#include "geometry/normals.h"
#include "geometry/quadrics.h"

namespace qloss {

Tensor make_points(const std::vector<MeshBatchItem>& items) {
  QLOSS_CHECK(!items.empty(), "make_targets: empty batch");
  const int64_t B = int64_t(items.size()), N = items[0].V->rows();
  std::vector<float> points(size_t(B * N * 3));
  for (int64_t b = 0; b < B; ++b) {
    const MatrixX3d& V = *items[size_t(b)].V;
    QLOSS_CHECK(V.rows() == N, "make_targets: sample ", b, " has ", V.rows(), " vertices, the first has ", N);
    for (int64_t i = 0; i < N * 3; ++i) points[size_t(b * N * 3 + i)] = float(V.data()[i]);
  }
  return Tensor::from({B, N, 3}, std::move(points));
}

LossTargets make_targets(const std::vector<MeshBatchItem>& items, NormalWeighting weighting) {
  LossTargets t;
  t.points = make_points(items);  // checks the batch
  const int64_t B = t.points.size(0), N = t.points.size(1);
  std::vector<float> quadrics(size_t(B * N * 16)), normals(size_t(B * N * 3));
  for (int64_t b = 0; b < B; ++b) {
    const MeshBatchItem& it = items[size_t(b)];
    const MatrixX16d Q = vertex_quadrics(*it.V, *it.F);
    const MatrixX3d n = per_vertex_normals(*it.V, *it.F, weighting);
    for (int64_t i = 0; i < N * 16; ++i) quadrics[size_t(b * N * 16 + i)] = float(Q.data()[i]);
    for (int64_t i = 0; i < N * 3; ++i) normals[size_t(b * N * 3 + i)] = float(n.data()[i]);
    t.meshes.push_back(*it.topology);
  }
  t.quadrics = Tensor::from({B, N, 16}, std::move(quadrics));
  t.normals = Tensor::from({B, N, 3}, std::move(normals));
  return t;
}

}  // namespace qloss
