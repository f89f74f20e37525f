// mesh.h: the mesh types of geometry/ (libigl conventions).
//
// V is #V by 3 (double), F is #F by 3 (int, 0-based vertex indices), rows are elements.
// Per-face planes are #F by 4 rows [n, d] with n·x + d = 0 (MatrixX4d).
#pragma once
#include <Eigen/Core>

namespace qloss {

using MatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX4d = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;

}  // namespace qloss
