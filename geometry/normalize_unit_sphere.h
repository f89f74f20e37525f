// normalize_unit_sphere.h: centre a shape and scale it into the unit sphere.
//
// As the paper's preprocessing code does: subtract the centre of the axis-aligned bounding box,
// ½(max + min), then divide by the largest vertex norm, so the farthest vertex lies at radius
// exactly 1. (The bounding-box centre is not the centre of the smallest enclosing sphere, so
// other vertices may be well inside.)
#pragma once
#include <Eigen/Core>

#include "geometry/mesh.h"

namespace qloss {

// The transform applied: U = (V - centre) / scale, so V = U · scale + centre.
struct UnitSphere {
  Eigen::RowVector3d centre = Eigen::RowVector3d::Zero();
  double scale = 1.0;
};

// Inputs:
//   V  #V by 3 vertex positions (at least one vertex, not all equal)
// Outputs:
//   U  #V by 3 normalised positions (may be the same matrix as V)
UnitSphere normalize_unit_sphere(const MatrixX3d& V, MatrixX3d& U);

}  // namespace qloss
