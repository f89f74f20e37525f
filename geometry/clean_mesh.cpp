// clean_mesh.cpp: weld, drop degenerate and duplicate faces, compact (see clean_mesh.h).
#include "geometry/clean_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <vector>

#include "core/rng.h"
#include "geometry/check_mesh.h"
#include "geometry/index_table.h"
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

  MatrixX3i G(F.rows(), 3);  // the kept faces, indexing W; its first `kept` rows are filled
  int kept = 0;
  // The faces kept so far, by their sorted vertex triple (index_table.h: a few bytes per face).
  const auto sorted = [&](int g) {
    std::array<int, 3> key = {G(g, 0), G(g, 1), G(g, 2)};
    std::sort(key.begin(), key.end());
    return key;
  };
  IndexTable seen([&](int g) {
    const std::array<int, 3> k = sorted(g);
    return splitmix64(uint32_t(k[0]) ^ splitmix64(uint32_t(k[1]) ^ splitmix64(uint32_t(k[2]))));
  }, [&](int g, int h) { return sorted(g) == sorted(h); });
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    G.row(kept) << J(F(f, 0)), J(F(f, 1)), J(F(f, 2));
    const Eigen::RowVector3d a = W.row(G(kept, 0));
    if ((W.row(G(kept, 1)) - a).cross(W.row(G(kept, 2)) - a).squaredNorm() == 0.0) {
      ++stats.zero_area_faces;
      continue;
    }
    if (seen.find_or_insert(kept) != kept) {
      ++stats.duplicate_faces;
      continue;
    }
    ++kept;
  }
  G.conservativeResize(kept, 3);
  Eigen::VectorXi unused;
  remove_unreferenced(W, G, CV, CF, unused);
  stats.unreferenced_vertices = W.rows() - CV.rows();
  return stats;
}

}  // namespace qloss
