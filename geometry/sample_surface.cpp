// sample_surface.cpp: area-weighted uniform surface sampling (see sample_surface.h).
#include "geometry/sample_surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "geometry/check_mesh.h"

namespace qloss {

void sample_surface(const MatrixX3d& V, const MatrixX3i& F, Eigen::Index n, Rng& rng, MatrixX3d& P, Eigen::VectorXi& I) {
  QLOSS_CHECK(n >= 0, "sample_surface: expected a sample count >= 0, got ", n);
  check_faces(F, V.rows(), "sample_surface");
  std::vector<double> cumulative(size_t(F.rows()));  // twice the area of faces 0..f
  double total = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V.row(F(f, 0));
    total += (V.row(F(f, 1)) - a).cross(V.row(F(f, 2)) - a).norm();
    cumulative[size_t(f)] = total;
  }
  QLOSS_CHECK(n == 0 || (total > 0.0 && std::isfinite(total)),
              "sample_surface: expected a mesh of positive finite area, got ", total / 2);
  P.resize(n, 3);
  I.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    // The first face whose running sum exceeds u: faces of zero area are never chosen.
    const double u = rng.uniform_double() * total;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    const int f = int(std::min<ptrdiff_t>(it - cumulative.begin(), F.rows() - 1));
    const double r1 = std::sqrt(rng.uniform_double()), r2 = rng.uniform_double();
    P.row(i) = (1.0 - r1) * V.row(F(f, 0)) + r1 * (1.0 - r2) * V.row(F(f, 1)) + r1 * r2 * V.row(F(f, 2));
    I(i) = f;
  }
}

}  // namespace qloss
