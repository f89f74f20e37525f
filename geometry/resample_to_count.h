// resample_to_count.h: any component to a mesh of exactly N vertices on the same surface.
//
// refine() (longest-edge bisection) when the mesh has fewer than N vertices, then simplify()
// (quadric edge collapse) down to exactly N. A mesh of exactly N vertices passes through
// unchanged (compacted if it has unreferenced vertices).
#pragma once
#include "geometry/mesh.h"
#include "geometry/simplify.h"

namespace qloss {

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles, one connected component (see simplify.h)
//   target_vertices  the exact vertex count of the output (2500 in Agarwal et al.)
//   options  passed to simplify()
// Outputs:
//   Vout  target_vertices by 3
//   Fout  #Fout by 3, oriented as F
void resample_to_count(const MatrixX3d& V, const MatrixX3i& F, int target_vertices, MatrixX3d& Vout,
                       MatrixX3i& Fout, const SimplifyOptions& options = {});

}  // namespace qloss
