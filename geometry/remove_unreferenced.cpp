// remove_unreferenced.cpp: compact a mesh's vertices (see remove_unreferenced.h).
#include "geometry/remove_unreferenced.h"

#include <vector>

#include "geometry/check_mesh.h"

namespace qloss {

void remove_unreferenced(const MatrixX3d& V, const MatrixX3i& F, MatrixX3d& U, MatrixX3i& G, Eigen::VectorXi& J) {
  check_faces(F, V.rows(), "remove_unreferenced");
  std::vector<int> new_index(static_cast<size_t>(V.rows()), -1);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) new_index[size_t(F(f, k))] = 0;
  int kept = 0;
  for (int& i : new_index)
    if (i == 0) i = kept++;
  J.resize(kept);
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if (new_index[size_t(v)] >= 0) J(new_index[size_t(v)]) = int(v);
  U.resize(kept, 3);
  for (int u = 0; u < kept; ++u) U.row(u) = V.row(J(u));
  G.resize(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) G(f, k) = new_index[size_t(F(f, k))];
}

}  // namespace qloss
