// check_mesh.h: the precondition of every function in geometry/ that takes a mesh.
//
// Readers guarantee valid indices; meshes built in code may not. One O(#F) check at the top
// of a function turns an out-of-range index into a qloss::Error instead of a wild read.
#pragma once
#include <Eigen/Core>

#include "core/error.h"
#include "geometry/mesh.h"

namespace qloss {

// Throws unless every index of F (#F by 3) lies in [0, vertex_count); `who` starts the message.
inline void check_faces(const MatrixX3i& F, Eigen::Index vertex_count, const char* who) {
  if (F.size() == 0) return;
  QLOSS_CHECK(F.minCoeff() >= 0 && F.maxCoeff() < vertex_count, who, ": expected face indices in [0, ", vertex_count,
              "), found indices in [", F.minCoeff(), ", ", F.maxCoeff(), "]");
}

}  // namespace qloss
