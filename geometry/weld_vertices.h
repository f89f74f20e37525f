// weld_vertices.h: merge vertices whose three coordinates are exactly equal.
//
// STL stores every triangle corner separately, and meshes from elsewhere may repeat vertices;
// welding turns such a soup back into an indexed mesh. Equality is exact (0.0 and -0.0 are
// equal); no tolerance is applied, so distinct points are never merged.
#pragma once
#include <Eigen/Core>

#include "geometry/mesh.h"

namespace qloss {

// Inputs:
//   V  #V by 3 vertex positions
// Outputs:
//   U  #U by 3 distinct positions, in the order of their first appearance in V
//   J  #V: vertex v of V is row J(v) of U
void weld_vertices(const MatrixX3d& V, MatrixX3d& U, Eigen::VectorXi& J);

}  // namespace qloss
