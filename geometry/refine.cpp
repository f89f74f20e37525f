// refine.cpp: longest-edge bisection (see refine.h).
//
// Edges live in a hash map from (min, max) to their faces; it is only ever looked up, never
// iterated, so its order cannot leak into the output. A split edge is erased and its key never
// comes back (the midpoint is a new vertex), so every edge is pushed on the heap exactly once and
// no popped entry is stale.
#include "geometry/refine.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "core/error.h"

namespace qloss {

namespace {

struct Edge {
  double length2;
  int a, b;  // a < b
};

// Orders the heap so that the longest edge, then the lowest (a, b), is on top.
struct Shorter {
  bool operator()(const Edge& x, const Edge& y) const {
    return std::tie(x.length2, y.a, y.b) < std::tie(y.length2, x.a, x.b);
  }
};

uint64_t edge_key(int a, int b) {
  return (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
}

struct Refinement {
  std::vector<Eigen::Vector3d> P;                           // positions
  std::vector<std::array<int, 3>> T;                        // triangles
  std::unordered_map<uint64_t, std::vector<int>> faces_of;  // edge key -> faces
  std::priority_queue<Edge, std::vector<Edge>, Shorter> heap;

  // Records that face f has the edge (a, b); a new edge goes on the heap.
  void add(int a, int b, int f) {
    auto [it, inserted] = faces_of.try_emplace(edge_key(a, b));
    it->second.push_back(f);
    if (inserted) heap.push({(P[a] - P[b]).squaredNorm(), std::min(a, b), std::max(a, b)});
  }

  // Splits the edge (a, b) at its midpoint m: each face (a, b, c), in its own rotation,
  // becomes (a, m, c) in place and (m, b, c) appended.
  void split(int a, int b) {
    const auto node = faces_of.extract(edge_key(a, b));
    const int m = static_cast<int>(P.size());
    P.push_back(0.5 * (P[a] + P[b]));
    for (int f : node.mapped()) {
      const std::array<int, 3> t = T[f];
      int k = 0;  // the face runs through the edge as t[k] -> t[k + 1]
      while (!(t[k] == a && t[(k + 1) % 3] == b) && !(t[k] == b && t[(k + 1) % 3] == a)) ++k;
      const int first = t[k], second = t[(k + 1) % 3], c = t[(k + 2) % 3];
      const int g = static_cast<int>(T.size());
      T[f][(k + 1) % 3] = m;  // (first, m, c)
      std::array<int, 3> half = t;
      half[k] = m;  // (m, second, c)
      T.push_back(half);
      std::vector<int>& sc = faces_of.at(edge_key(second, c));
      *std::find(sc.begin(), sc.end(), f) = g;
      add(first, m, f);
      add(m, second, g);
      add(m, c, f);
      add(m, c, g);
    }
  }
};

}  // namespace

int refine_splits(const MatrixX3d& V, const MatrixX3i& F, int target_vertices) {
  const int nv = static_cast<int>(V.rows());
  std::vector<uint8_t> referenced(nv, 0);
  for (Eigen::Index i = 0; i < F.size(); ++i) {
    QLOSS_CHECK(F.data()[i] >= 0 && F.data()[i] < nv, "refine: vertex index ", F.data()[i],
                " out of range 0 to ", nv - 1);
    referenced[F.data()[i]] = 1;
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    QLOSS_CHECK(F(f, 0) != F(f, 1) && F(f, 1) != F(f, 2) && F(f, 2) != F(f, 0), "refine: face ", f,
                " repeats a vertex");
  return std::max(0, target_vertices - static_cast<int>(std::count(referenced.begin(), referenced.end(), 1)));
}

void refine(const MatrixX3d& V, const MatrixX3i& F, int target_vertices, MatrixX3d& Vout,
            MatrixX3i& Fout) {
  const int nv = static_cast<int>(V.rows());
  const int splits = refine_splits(V, F, target_vertices);
  if (splits <= 0) {
    Vout = V;
    Fout = F;
    return;
  }
  Refinement R;
  for (int v = 0; v < nv; ++v) R.P.push_back(V.row(v).transpose());
  for (Eigen::Index f = 0; f < F.rows(); ++f) R.T.push_back({F(f, 0), F(f, 1), F(f, 2)});
  for (int f = 0; f < static_cast<int>(R.T.size()); ++f)
    for (int k = 0; k < 3; ++k) R.add(R.T[f][k], R.T[f][(k + 1) % 3], f);
  for (int s = 0; s < splits; ++s) {
    QLOSS_CHECK(!R.heap.empty(), "refine: the mesh has no edge to split");
    const Edge e = R.heap.top();
    R.heap.pop();
    R.split(e.a, e.b);
  }
  Vout.resize(static_cast<Eigen::Index>(R.P.size()), 3);
  for (size_t v = 0; v < R.P.size(); ++v) Vout.row(v) = R.P[v].transpose();
  Fout.resize(static_cast<Eigen::Index>(R.T.size()), 3);
  for (size_t f = 0; f < R.T.size(); ++f)
    for (int k = 0; k < 3; ++k) Fout(f, k) = R.T[f][k];
}

}  // namespace qloss
