// clean_mesh.cpp: weld, drop degenerate and duplicate faces, compact (see clean_mesh.h).
#include "geometry/clean_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <set>
#include <vector>

#include "geometry/check_mesh.h"
#include "geometry/remove_unreferenced.h"
#include "geometry/weld_vertices.h"

namespace qloss {

CleanStats clean_mesh(const MatrixX3d& V, const MatrixX3i& F, MatrixX3d& CV, MatrixX3i& CF) {
  check_faces(F, V.rows(), "clean_mesh");
  CleanStats stats;
  MatrixX3d W;
  Eigen::VectorXi J;
  weld_vertices(V, W, J);
  stats.duplicate_vertices = V.rows() - W.rows();

  std::set<std::array<int, 3>> seen;  // sorted vertex triples of the faces kept so far
  std::vector<int> kept;              // 3 per kept face, indexing W
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const std::array<int, 3> t = {J(F(f, 0)), J(F(f, 1)), J(F(f, 2))};
    const Eigen::RowVector3d a = W.row(t[0]);
    if ((W.row(t[1]) - a).cross(W.row(t[2]) - a).squaredNorm() == 0.0) {
      ++stats.zero_area_faces;
      continue;
    }
    std::array<int, 3> key = t;
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) {
      ++stats.duplicate_faces;
      continue;
    }
    kept.insert(kept.end(), t.begin(), t.end());
  }
  const MatrixX3i G = Eigen::Map<const MatrixX3i>(kept.data(), Eigen::Index(kept.size() / 3), 3);
  Eigen::VectorXi unused;
  remove_unreferenced(W, G, CV, CF, unused);
  stats.unreferenced_vertices = W.rows() - CV.rows();
  return stats;
}

}  // namespace qloss
