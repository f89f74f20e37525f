// batch.cpp: packing meshes into tensors; quadrics and normals from geometry/.
#include "tools/train/batch.h"

#include "core/error.h"
#include "geometry/normals.h"
#include "geometry/quadrics.h"

namespace qloss {

LossTargets make_targets(const std::vector<MeshBatchItem>& items, NormalWeighting weighting) {
  QLOSS_CHECK(!items.empty(), "make_targets: empty batch");
  const int64_t B = int64_t(items.size()), N = items[0].V->rows();
  std::vector<float> points(size_t(B * N * 3)), quadrics(size_t(B * N * 16)), normals(size_t(B * N * 3));
  LossTargets t;
  for (int64_t b = 0; b < B; ++b) {
    const MeshBatchItem& it = items[size_t(b)];
    QLOSS_CHECK(it.V->rows() == N, "make_targets: sample ", b, " has ", it.V->rows(), " vertices, the first has ", N);
    const MatrixX16d Q = vertex_quadrics(*it.V, *it.F);
    const MatrixX3d n = per_vertex_normals(*it.V, *it.F, weighting);
    for (int64_t i = 0; i < N * 3; ++i) points[size_t(b * N * 3 + i)] = float(it.V->data()[i]);
    for (int64_t i = 0; i < N * 16; ++i) quadrics[size_t(b * N * 16 + i)] = float(Q.data()[i]);
    for (int64_t i = 0; i < N * 3; ++i) normals[size_t(b * N * 3 + i)] = float(n.data()[i]);
    t.meshes.push_back(*it.topology);
  }
  t.points = Tensor::from({B, N, 3}, std::move(points));
  t.quadrics = Tensor::from({B, N, 16}, std::move(quadrics));
  t.normals = Tensor::from({B, N, 3}, std::move(normals));
  return t;
}

}  // namespace qloss
