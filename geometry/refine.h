// refine.h: longest-edge bisection up to a vertex count, without changing the surface.
//
// A component with fewer vertices than the target (ABC parts of a few hundred vertices) is
// refined first: the longest edge is split at its midpoint and each of its faces into two,
// repeatedly (Rivara's longest-edge bisection keeps the triangles' angles bounded). Every new
// vertex lies on an existing edge, so the surface is exactly the same point set; simplify()
// (or resample_to_count) then brings the mesh to the exact count.
#pragma once
#include "geometry/mesh.h"

namespace qloss {

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles (any edge may be in any number of faces; all are split)
//   target_vertices  the number of referenced vertices to reach
// Outputs:
//   Vout  (#V + s) by 3: V followed by the s new midpoints, s = max(0, target - #referenced)
//   Fout  (#F + Σ faces of the split edges) by 3: each split face keeps its row and orientation,
//         its second half is appended
// Ties between equally long edges go to the lowest (min index, max index) pair. Throws if F has
// no edge to split.
void refine(const MatrixX3d& V, const MatrixX3i& F, int target_vertices, MatrixX3d& Vout,
            MatrixX3i& Fout);

// s above: how many midpoints refine would add (0: it would only copy the mesh). Checks F as
// refine does (indices in range, no face repeating a vertex; throws).
int refine_splits(const MatrixX3d& V, const MatrixX3i& F, int target_vertices);

}  // namespace qloss
