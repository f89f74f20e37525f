// adjacency.h: which vertices and faces surround each vertex.
//
// Lists are sorted ascending and free of repeats, so they are the same whatever the face order.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "geometry/mesh.h"

namespace qloss {

// Inputs:
//   F             #F by 3 triangles
//   vertex_count  #V (at least F.maxCoeff() + 1)
// Returns #V lists: the vertices joined to v by an edge of some face (its 1-ring).
std::vector<std::vector<int>> vertex_adjacency(const MatrixX3i& F, Eigen::Index vertex_count);

// Returns #V lists: the faces that have v as a corner.
std::vector<std::vector<int>> vertex_faces(const MatrixX3i& F, Eigen::Index vertex_count);

}  // namespace qloss
