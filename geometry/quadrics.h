// quadrics.h: face planes and per-vertex error quadrics (Garland & Heckbert, SIGGRAPH 1997).
//
// The plane of a face is p = [n̂, -n̂·v0] with unit normal n̂, so for a homogeneous point
// x = [x y z 1], p·x is the signed distance from x to the plane. The quadric of a vertex sums
// p pᵀ over its incident faces; xᵀ Q x is then the sum of squared distances from x to those
// planes. This is the matrix that the quadric loss (Agarwal et al., BMVC 2019) evaluates at
// every predicted point.
#pragma once
#include <Eigen/Core>

#include "geometry/mesh.h"

namespace qloss {

// Quadrics are stored one per row: the 4 by 4 matrix Q_v row-major in 16 columns.
using MatrixX16d = Eigen::Matrix<double, Eigen::Dynamic, 16, Eigen::RowMajor>;

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles
// Returns #F by 4 planes [n̂x n̂y n̂z d]; a zero row for a face of zero area (no defined normal).
MatrixX4d face_planes(const MatrixX3d& V, const MatrixX3i& F);

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles
// Returns #V by 16: row v is Q_v = Σ_{faces f ∋ v} p_f p_fᵀ (symmetric positive semi-definite),
// summed in increasing face order; zero for a vertex in no face.
MatrixX16d vertex_quadrics(const MatrixX3d& V, const MatrixX3i& F);

}  // namespace qloss
