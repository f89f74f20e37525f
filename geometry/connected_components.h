// connected_components.h: split a mesh into the parts whose faces share vertices.
//
// Two faces are connected when they share a vertex (so parts that touch at a single vertex are
// one component). Components are numbered by their lowest face index: face 0 is in component
// 0, the first face not in component 0 starts component 1, and so on. The paper's
// preprocessing splits every ABC model into components before simplifying each one.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "geometry/mesh.h"

namespace qloss {

// Inputs:
//   F  #F by 3 triangles
// Outputs:
//   C  #F: the component of each face, in 0 .. count-1
// Returns the number of components.
int connected_components(const MatrixX3i& F, Eigen::VectorXi& C);

// Each component as its own compact mesh (remove_unreferenced.h): faces in their order in F,
// vertices in their order in V.
// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles
//   C  #F component of each face, as from connected_components
// Outputs:
//   Vs, Fs  one vertex matrix and one face matrix per component, in component order
void component_meshes(const MatrixX3d& V, const MatrixX3i& F, const Eigen::VectorXi& C,
                      std::vector<MatrixX3d>& Vs, std::vector<MatrixX3i>& Fs);

}  // namespace qloss
