// quadrics.cpp: face planes and per-vertex quadrics (see quadrics.h).
#include "geometry/quadrics.h"

#include <Eigen/Geometry>

#include "geometry/check_mesh.h"

namespace qloss {

MatrixX4d face_planes(const MatrixX3d& V, const MatrixX3i& F) {
  check_faces(F, V.rows(), "face_planes");
  MatrixX4d P = MatrixX4d::Zero(F.rows(), 4);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d v0 = V.row(F(f, 0));
    const Eigen::RowVector3d n = (V.row(F(f, 1)) - v0).cross(V.row(F(f, 2)) - v0);
    const double length = n.norm();
    if (!(length > 0.0)) continue;  // zero area: no plane
    const Eigen::RowVector3d unit = n / length;
    // Element by element: `P.row(f) << unit, d` makes GCC 12 warn (-Warray-bounds, a false alarm
    // on the vector load Eigen emits for the 3-vector).
    P(f, 0) = unit(0), P(f, 1) = unit(1), P(f, 2) = unit(2), P(f, 3) = -unit.dot(v0);
  }
  return P;
}

MatrixX16d vertex_quadrics(const MatrixX3d& V, const MatrixX3i& F) {
  const MatrixX4d P = face_planes(V, F);
  MatrixX16d Q = MatrixX16d::Zero(V.rows(), 16);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> pp = P.row(f).transpose() * P.row(f);
    const Eigen::Map<const Eigen::Matrix<double, 1, 16>> flat(pp.data());
    for (int k = 0; k < 3; ++k) Q.row(F(f, k)) += flat;
  }
  return Q;
}

}  // namespace qloss
