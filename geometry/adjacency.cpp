// adjacency.cpp: vertex 1-rings and incident faces (see adjacency.h).
#include "geometry/adjacency.h"

#include <algorithm>

#include "geometry/check_mesh.h"

namespace qloss {

std::vector<std::vector<int>> vertex_adjacency(const MatrixX3i& F, Eigen::Index vertex_count) {
  check_faces(F, vertex_count, "vertex_adjacency");
  std::vector<std::vector<int>> A(static_cast<size_t>(vertex_count));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a == b) continue;
      A[size_t(a)].push_back(b);
      A[size_t(b)].push_back(a);
    }
  for (auto& ring : A) {
    std::sort(ring.begin(), ring.end());
    ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
  }
  return A;
}

std::vector<std::vector<int>> vertex_faces(const MatrixX3i& F, Eigen::Index vertex_count) {
  check_faces(F, vertex_count, "vertex_faces");
  std::vector<std::vector<int>> VF(static_cast<size_t>(vertex_count));
  std::vector<int> count(static_cast<size_t>(vertex_count), 0);  // an upper bound, so each list is allocated once
  for (Eigen::Index i = 0; i < F.size(); ++i) ++count[size_t(F.data()[i])];
  for (size_t v = 0; v < VF.size(); ++v) VF[v].reserve(size_t(count[v]));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      auto& faces = VF[size_t(F(f, k))];
      if (faces.empty() || faces.back() != int(f)) faces.push_back(int(f));  // a repeated corner counts once
    }
  return VF;
}

}  // namespace qloss
