// sample_surface.h: points spread uniformly over a mesh's area.
//
// Each sample picks a face with probability proportional to its area (binary search in the
// running sum of areas, in face order) and then a uniform point of that triangle with the
// square-root rule (Osada et al., "Shape distributions", 2002):
//   p = (1 - √r1) a + √r1 (1 - r2) b + √r1 r2 c,   r1, r2 uniform in [0, 1).
// Three uniform doubles are drawn per sample, in order, from the given generator, so a seed
// gives the same samples everywhere.
#pragma once
#include <Eigen/Core>

#include "core/rng.h"
#include "geometry/mesh.h"

namespace qloss {

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles, of positive total area
//   n  number of samples
//   rng  advanced by 3 n draws
// Outputs:
//   P  n by 3 sample positions
//   I  n: the face each sample lies on
void sample_surface(const MatrixX3d& V, const MatrixX3i& F, Eigen::Index n, Rng& rng, MatrixX3d& P, Eigen::VectorXi& I);

}  // namespace qloss
