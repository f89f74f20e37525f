// mesh_fixtures.h: small synthetic meshes for the geometry suite.
//
// A unit cube (8 vertices, 12 outward triangles), a tetrahedron, two disjoint tetrahedra, and a
// torus grid of nu by nv quads (2 nu nv triangles): closed, curved, with many faces for the
// tree and metric tests. All are written out explicitly so every count is known in advance.
#pragma once
#include <cmath>

#include "geometry/mesh.h"

namespace qloss::test {

inline void unit_cube(MatrixX3d& V, MatrixX3i& F) {
  V.resize(8, 3);
  for (int i = 0; i < 8; ++i) V.row(i) << (i & 1), (i >> 1) & 1, (i >> 2) & 1;
  F.resize(12, 3);
  F << 0, 2, 1, 1, 2, 3,  // z = 0
      4, 5, 6, 5, 7, 6,   // z = 1
      0, 1, 4, 1, 5, 4,   // y = 0
      2, 6, 3, 3, 6, 7,   // y = 1
      0, 4, 2, 2, 4, 6,   // x = 0
      1, 3, 5, 3, 7, 5;   // x = 1
}

inline void tetrahedron(MatrixX3d& V, MatrixX3i& F) {
  V.resize(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  F.resize(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
}

// A mesh (V0, F0) and a copy of it shifted by (3, 0, 0): two components, the copy's vertices after.
inline void two_copies(const MatrixX3d& V0, const MatrixX3i& F0, MatrixX3d& V, MatrixX3i& F) {
  V.resize(2 * V0.rows(), 3);
  V << V0, V0.rowwise() + Eigen::RowVector3d(3, 0, 0);
  F.resize(2 * F0.rows(), 3);
  F << F0, F0.array() + int(V0.rows());
}

// The tetrahedron twice (two_copies): 8 vertices, 8 faces.
inline void two_tetrahedra(MatrixX3d& V, MatrixX3i& F) {
  MatrixX3d T;
  MatrixX3i G;
  tetrahedron(T, G);
  two_copies(T, G, V, F);
}

// Torus with radii R > r around the z axis, nu segments around z and nv around the tube.
inline void torus(int nu, int nv, double R, double r, MatrixX3d& V, MatrixX3i& F) {
  V.resize(nu * nv, 3);
  F.resize(2 * nu * nv, 3);
  const double two_pi = 2.0 * M_PI;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const double u = two_pi * i / nu, v = two_pi * j / nv;
      V.row(i * nv + j) << (R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
          r * std::sin(v);
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j;
      const int c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
      F.row(2 * a) << a, b, c;
      F.row(2 * a + 1) << a, c, d;
    }
  }
}

}  // namespace qloss::test
