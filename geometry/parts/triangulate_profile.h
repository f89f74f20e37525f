// triangulate_profile.h: a fine triangulation of a planar polygon with holes.
//
// The caps of the extruded parts and the end discs of the revolved ones. Three steps:
//   1. the holes are bridged into the outline at mutually visible points and the resulting
//      polygon is cut into ears (Eberly, "Triangulation by Ear Clipping", 2002);
//   2. Lawson flips make the triangulation constrained Delaunay (de Berg et al., "Computational
//      Geometry", ch. 9): boundary edges are never flipped;
//   3. the longest interior edge is split at its midpoint, and flips restore the Delaunay
//      property, until no interior edge is longer than max_edge (Rivara-style refinement).
// No boundary edge is ever split, so a wall built on the same loops shares every boundary vertex
// with the cap: the solid is watertight by construction.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/parts/parts_profile.h"

namespace qloss {

using MatrixX2d = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

// Inputs:
//   loops     loops[0] the counter-clockwise outline, loops[1..] clockwise holes strictly inside
//             it and apart from each other; no loop touches itself
//   max_edge  the longest interior edge allowed (boundary edges are kept as given)
// Outputs:
//   P  #P by 2 points: the loop points in order (loops[0], then loops[1], ...), then the interior
//      points that refinement added
//   T  #T by 3 counter-clockwise triangles (indices into P)
void triangulate_profile(const std::vector<Polyline2>& loops, double max_edge, MatrixX2d& P, MatrixX3i& T);

}  // namespace qloss
