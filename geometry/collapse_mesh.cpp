// collapse_mesh.cpp: the edge-collapse mesh of simplify() (see collapse_mesh.h).
#include "geometry/collapse_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "geometry/adjacency.h"
#include "geometry/remove_unreferenced.h"

namespace qloss {

namespace {

bool face_has(const CollapseMesh& M, int f, int a) {
  return M.F(f, 0) == a || M.F(f, 1) == a || M.F(f, 2) == a;
}

// The corner of face f that is neither a nor b.
int third_corner(const CollapseMesh& M, int f, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (M.F(f, k) != a && M.F(f, k) != b) return M.F(f, k);
  return -1;
}

// Whether u has a live face whose other two corners are a and b.
bool has_face(const CollapseMesh& M, int u, int a, int b) {
  for (int f : M.VF[u])
    if (face_has(M, f, a) && face_has(M, f, b)) return true;
  return false;
}

void erase_face(int f, std::vector<int>& faces) {
  faces.erase(std::find(faces.begin(), faces.end(), f));
}

}  // namespace

double triangle_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c, Eigen::Vector3d& n) {
  n = (b - a).cross(c - a);
  const double sum = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  return sum > 0.0 ? 2.0 * std::sqrt(3.0) * n.norm() / sum : 0.0;
}

void collapse_mesh(const MatrixX3d& V, const MatrixX3i& F, CollapseMesh& M) {
  const int nv = static_cast<int>(V.rows());
  const int nf = static_cast<int>(F.rows());
  QLOSS_CHECK(V.allFinite(), "collapse_mesh: V has a non-finite coordinate");
  M.VF = vertex_faces(F, nv);  // checks the indices
  // Every edge as (min, max) with its face, sorted so that equal edges are adjacent.
  std::vector<std::array<int, 3>> edges;
  edges.reserve(3 * static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      QLOSS_CHECK(a != b, "collapse_mesh: face ", f, " repeats vertex ", a);
      edges.push_back({std::min(a, b), std::max(a, b), f});
    }
  }
  std::sort(edges.begin(), edges.end());
  M.V = V;
  M.F = F;
  M.face_alive.assign(nf, 1);
  M.vertex_alive.assign(nv, 0);
  M.boundary.assign(nv, 0);
  M.frozen.assign(nv, 0);
  M.stamp.assign(nv, 0);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1]) ++j;
    if (j - i == 1) M.boundary[edges[i][0]] = M.boundary[edges[i][1]] = 1;
    if (j - i > 2) M.frozen[edges[i][0]] = M.frozen[edges[i][1]] = 1;
    i = j;
  }
  M.live_vertices = 0;
  for (int v = 0; v < nv; ++v) {
    M.vertex_alive[v] = !M.VF[v].empty();
    M.live_vertices += M.vertex_alive[v];
  }
}

std::vector<int> vertex_neighbors(const CollapseMesh& M, int u) {
  std::vector<int> N;
  N.reserve(2 * M.VF[u].size());
  for (int f : M.VF[u])
    for (int k = 0; k < 3; ++k)
      if (M.F(f, k) != u) N.push_back(M.F(f, k));
  std::sort(N.begin(), N.end());
  N.erase(std::unique(N.begin(), N.end()), N.end());
  return N;
}

bool link_condition(const CollapseMesh& M, int u, int v) {
  if (M.frozen[u] || M.frozen[v]) return false;
  std::vector<int> opposite;  // third corners of the faces of edge (u, v)
  for (int f : M.VF[u])
    if (face_has(M, f, v)) opposite.push_back(third_corner(M, f, u, v));
  if (opposite.empty()) return false;  // not an edge
  const bool interior = opposite.size() == 2;
  if (interior && M.boundary[u] && M.boundary[v]) return false;  // would pinch the boundary
  // Every vertex of the dying faces must keep a face (no isolated triangle or ear vanishes).
  if (M.VF[u].size() + M.VF[v].size() <= 2 * opposite.size()) return false;
  for (int w : opposite)
    if (M.VF[w].size() < 2) return false;
  const std::vector<int> Nu = vertex_neighbors(M, u), Nv = vertex_neighbors(M, v);
  std::vector<int> common;
  std::set_intersection(Nu.begin(), Nu.end(), Nv.begin(), Nv.end(), std::back_inserter(common));
  std::sort(opposite.begin(), opposite.end());
  if (common != opposite) return false;
  // The edge (a, b) of the two opposite corners must not be in both links (a tetrahedron).
  return !(interior && has_face(M, u, opposite[0], opposite[1]) &&
           has_face(M, v, opposite[0], opposite[1]));
}

double collapse_quality(const CollapseMesh& M, int u, int v, const Eigen::Vector3d& p,
                        double min_cos) {
  constexpr double kDegenerate = 1e-12;  // a quality below this has no usable normal
  double worst = 1.0;
  for (int w : {u, v}) {
    for (int f : M.VF[w]) {
      if (face_has(M, f, u) && face_has(M, f, v)) continue;  // dies with the edge
      std::array<Eigen::Vector3d, 3> c;
      for (int k = 0; k < 3; ++k) c[k] = M.V.row(M.F(f, k)).transpose();
      Eigen::Vector3d n_old, n_new;
      const double q_old = triangle_quality(c[0], c[1], c[2], n_old);
      for (int k = 0; k < 3; ++k)
        if (M.F(f, k) == w) c[k] = p;
      const double q_new = triangle_quality(c[0], c[1], c[2], n_new);
      if (!(q_new > kDegenerate)) {
        if (q_old > kDegenerate) return -1.0;  // becomes degenerate
        continue;                              // was degenerate already: may stay so
      }
      if (q_old > kDegenerate && n_old.dot(n_new) < min_cos * n_old.norm() * n_new.norm())
        return -1.0;  // turns too far
      worst = std::min(worst, q_new);
    }
  }
  return worst;
}

void collapse_edge(int u, int v, const Eigen::Vector3d& p, CollapseMesh& M) {
  std::vector<int> moved;  // faces of v that become faces of u
  for (int f : M.VF[v]) {
    if (face_has(M, f, u)) {
      M.face_alive[f] = 0;
      erase_face(f, M.VF[third_corner(M, f, u, v)]);
      erase_face(f, M.VF[u]);
    } else {
      for (int k = 0; k < 3; ++k)
        if (M.F(f, k) == v) M.F(f, k) = u;
      moved.push_back(f);
    }
  }
  std::vector<int> merged;
  merged.reserve(M.VF[u].size() + moved.size());
  std::merge(M.VF[u].begin(), M.VF[u].end(), moved.begin(), moved.end(),
             std::back_inserter(merged));
  M.VF[u] = std::move(merged);
  M.VF[v].clear();
  M.V.row(u) = p.transpose();
  M.vertex_alive[v] = 0;
  M.boundary[u] = M.boundary[u] || M.boundary[v];
  ++M.stamp[u];
  ++M.stamp[v];
  --M.live_vertices;
}

void live_mesh(const CollapseMesh& M, MatrixX3d& Vout, MatrixX3i& Fout) {
  MatrixX3i live(std::count(M.face_alive.begin(), M.face_alive.end(), 1), 3);
  for (int f = 0, row = 0; f < static_cast<int>(M.F.rows()); ++f)
    if (M.face_alive[f]) live.row(row++) = M.F.row(f);
  Eigen::VectorXi J;  // the vertices a live face uses are exactly the live vertices
  remove_unreferenced(M.V, live, Vout, Fout, J);
}

}  // namespace qloss
