// simplify_test_meshes.h: synthetic meshes and mesh properties for the simplify/refine suites.
//
// An icosphere, a cube tessellated into n by n grids per side (flat sides, sharp creases), a
// bumpy or flat open grid on [0, 1]², and the checks the tests share: edge-manifold and
// consistently oriented, every vertex referenced, largest normal turn between two meshes.
#pragma once
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "geometry/mesh.h"

namespace qloss::test {

inline void from_lists(const std::vector<Eigen::Vector3d>& P,
                       const std::vector<std::array<int, 3>>& T, MatrixX3d& V, MatrixX3i& F) {
  V.resize(static_cast<Eigen::Index>(P.size()), 3);
  for (size_t i = 0; i < P.size(); ++i) V.row(i) = P[i].transpose();
  F.resize(static_cast<Eigen::Index>(T.size()), 3);
  for (size_t i = 0; i < T.size(); ++i) F.row(i) << T[i][0], T[i][1], T[i][2];
}

// Icosahedron subdivided `levels` times (each triangle into 4), on the unit sphere, outward.
// 10·4^levels + 2 vertices.
inline void icosphere(int levels, MatrixX3d& V, MatrixX3i& F) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> P = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : P) p.normalize();
  std::vector<std::array<int, 3>> T = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto [it, inserted] = mid.try_emplace({std::min(a, b), std::max(a, b)}, (int)P.size());
      if (inserted) P.push_back((P[a] + P[b]).normalized());
      return it->second;
    };
    std::vector<std::array<int, 3>> next;
    for (auto [a, b, c] : T) {
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}});
    }
    T = std::move(next);
  }
  from_lists(P, T, V, F);
}

// The cube [-1, 1]³ with each side an n by n grid of squares cut into two triangles, outward.
// 6n² + 2 vertices.
inline void cube_grid(int n, MatrixX3d& V, MatrixX3i& F) {
  std::map<std::array<int, 3>, int> index;  // lattice point -> vertex
  std::vector<Eigen::Vector3d> P;
  std::vector<std::array<int, 3>> T;
  auto vertex = [&](std::array<int, 3> q) {
    auto [it, inserted] = index.try_emplace(q, (int)P.size());
    if (inserted)
      P.push_back(Eigen::Vector3d(q[0], q[1], q[2]) * (2.0 / n) - Eigen::Vector3d::Ones());
    return it->second;
  };
  for (int d = 0; d < 3; ++d) {
    const int a1 = (d + 1) % 3, a2 = (d + 2) % 3;  // e_a1 × e_a2 = e_d
    for (int side : {0, n}) {
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          std::array<int, 4> c;
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            std::array<int, 3> q;
            q[d] = side;
            q[a1] = i + di[k];
            q[a2] = j + dj[k];
            c[k] = vertex(q);
          }
          if (side == n) {
            T.push_back({c[0], c[1], c[2]});
            T.push_back({c[0], c[2], c[3]});
          } else {
            T.push_back({c[0], c[2], c[1]});
            T.push_back({c[0], c[3], c[2]});
          }
        }
      }
    }
  }
  from_lists(P, T, V, F);
}

// An open (n+1) by (n+1) grid on [0, 1]² with z = bump·sin(πx)·sin(πy) (0 on the boundary),
// normals towards +z.
inline void open_grid(int n, double bump, MatrixX3d& V, MatrixX3i& F) {
  std::vector<Eigen::Vector3d> P;
  std::vector<std::array<int, 3>> T;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = double(i) / n, y = double(j) / n;
      P.push_back({x, y, bump * std::sin(M_PI * x) * std::sin(M_PI * y)});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      T.push_back({a, b, c});
      T.push_back({a, c, d});
    }
  from_lists(P, T, V, F);
}

// Number of edges per count of faces (index 1: boundary, 2: interior, 3+: non-manifold), and
// whether every interior edge is used once in each direction (consistent orientation).
struct EdgeCensus {
  std::array<int, 4> by_faces{};  // [0] unused; [3] counts edges in 3 or more faces
  bool consistently_oriented = true;
};

inline EdgeCensus edge_census(const MatrixX3i& F) {
  std::map<std::pair<int, int>, std::array<int, 2>> uses;  // (min, max) -> [forward, backward]
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      uses[{std::min(a, b), std::max(a, b)}][a < b ? 0 : 1] += 1;
    }
  EdgeCensus c;
  for (const auto& [e, u] : uses) {
    c.by_faces[std::min(3, u[0] + u[1])] += 1;
    if (u[0] > 1 || u[1] > 1) c.consistently_oriented = false;
  }
  return c;
}

inline bool all_referenced(int nv, const MatrixX3i& F) {
  std::vector<char> seen(nv, 0);
  for (Eigen::Index i = 0; i < F.size(); ++i) seen[F.data()[i]] = 1;
  return std::all_of(seen.begin(), seen.end(), [](char s) { return s != 0; });
}

// The unnormalised normal of face f.
inline Eigen::Vector3d face_normal(const MatrixX3d& V, const MatrixX3i& F, Eigen::Index f) {
  const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return (b - a).cross(c - a);
}

}  // namespace qloss::test
