// connected_components.cpp: union-find over vertices, labels in face order (see
// connected_components.h).
#include "geometry/connected_components.h"

#include <numeric>

#include "geometry/check_mesh.h"
#include "geometry/remove_unreferenced.h"

namespace qloss {
namespace {

// The representative of v's set, halving the path as it goes.
int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

}  // namespace

int connected_components(const MatrixX3i& F, Eigen::VectorXi& C) {
  const int vertex_count = F.size() > 0 ? F.maxCoeff() + 1 : 0;
  check_faces(F, vertex_count, "connected_components");
  std::vector<int> parent(static_cast<size_t>(vertex_count));
  std::iota(parent.begin(), parent.end(), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 1; k < 3; ++k) {
      const int a = find_root(parent, F(f, 0)), b = find_root(parent, F(f, k));
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<int> label(static_cast<size_t>(vertex_count), -1);  // component of each root, once seen
  int count = 0;
  C.resize(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    int& l = label[size_t(find_root(parent, F(f, 0)))];
    if (l < 0) l = count++;
    C(f) = l;
  }
  return count;
}

void component_meshes(const MatrixX3d& V, const MatrixX3i& F, const Eigen::VectorXi& C,
                      std::vector<MatrixX3d>& Vs, std::vector<MatrixX3i>& Fs) {
  QLOSS_CHECK(C.size() == F.rows() && (C.size() == 0 || C.minCoeff() >= 0),
              "component_meshes: expected one component id >= 0 per face, got ", C.size(), " for ", F.rows(), " faces");
  const int count = C.size() > 0 ? C.maxCoeff() + 1 : 0;
  std::vector<std::vector<int>> faces(static_cast<size_t>(count));
  for (Eigen::Index f = 0; f < F.rows(); ++f) faces[size_t(C(f))].push_back(int(f));
  Vs.assign(size_t(count), MatrixX3d());
  Fs.assign(size_t(count), MatrixX3i());
  for (int c = 0; c < count; ++c) {
    MatrixX3i part(Eigen::Index(faces[c].size()), 3);
    for (size_t i = 0; i < faces[c].size(); ++i) part.row(Eigen::Index(i)) = F.row(faces[c][i]);
    Eigen::VectorXi unused;
    remove_unreferenced(V, part, Vs[c], Fs[c], unused);
  }
}

}  // namespace qloss
