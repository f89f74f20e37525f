// remove_unreferenced.h: drop the vertices that no face uses, renumbering the faces.
#pragma once
#include <Eigen/Core>

#include "geometry/mesh.h"

namespace qloss {

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles
// Outputs:
//   U  #U by 3 the referenced vertices, in their order in V
//   G  #F by 3 the same triangles, indexing U
//   J  #U: row u of U is row J(u) of V
void remove_unreferenced(const MatrixX3d& V, const MatrixX3i& F, MatrixX3d& U, MatrixX3i& G, Eigen::VectorXi& J);

}  // namespace qloss
