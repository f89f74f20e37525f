// clean_mesh.h: the repairs every raw CAD mesh gets before it is used.
//
// In order: weld exactly equal vertices (weld_vertices.h); drop faces of zero area (including
// those with a repeated vertex); drop duplicate faces, i.e. faces on the same three vertices in
// any order or orientation, keeping the first; drop vertices that no face uses. Vertices keep
// the order of their first appearance, faces their order in F, so the result is deterministic.
#pragma once
#include <Eigen/Core>

#include "geometry/mesh.h"

namespace qloss {

// What clean_mesh removed, for logs.
struct CleanStats {
  Eigen::Index duplicate_vertices = 0;
  Eigen::Index zero_area_faces = 0;
  Eigen::Index duplicate_faces = 0;
  Eigen::Index unreferenced_vertices = 0;
};

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles
// Outputs:
//   CV  #CV by 3 cleaned vertex positions
//   CF  #CF by 3 cleaned triangles, indexing CV
CleanStats clean_mesh(const MatrixX3d& V, const MatrixX3i& F, MatrixX3d& CV, MatrixX3i& CF);

}  // namespace qloss
