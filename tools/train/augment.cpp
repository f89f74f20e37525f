// augment.cpp: random anisotropic scaling and small rotations, as the paper code draws them.
#include "tools/train/augment.h"

#include <algorithm>
#include <cmath>

#include "geometry/normalize_unit_sphere.h"

namespace qloss {

std::vector<Variant> epoch_order(int64_t samples, bool augment, Rng rng) {
  std::vector<Variant> order;
  for (int64_t i = 0; i < samples; ++i) {
    if (augment) {
      order.push_back({i, true, false});
      order.push_back({i, false, true});
      order.push_back({i, true, true});
    }
    order.push_back({i, false, false});
  }
  for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(uint32_t(i))]);  // Fisher-Yates
  return order;
}

MatrixX3d augment_vertices(const MatrixX3d& V, const Variant& v, Rng& rng) {
  MatrixX3d W = V;
  if (v.scale) {
    const double s = 0.5 + rng.uniform_double();
    W.col(rng.below(2) == 0 ? 0 : 2) *= s;  // x or z, never y
  }
  if (v.rotate) {
    const double a = std::clamp(0.1 * double(rng.normal()), -0.1, 0.1) * 3.141592653589793;
    const double c = std::cos(a), s = std::sin(a);
    Eigen::Matrix3d R;
    switch (rng.below(3)) {
      case 0: R << 1, 0, 0, 0, c, -s, 0, s, c; break;
      case 1: R << c, 0, s, 0, 1, 0, -s, 0, c; break;
      default: R << c, -s, 0, s, c, 0, 0, 0, 1; break;
    }
    W = W * R;  // row vectors times R, as np.dot(vertices, R)
  }
  MatrixX3d U;
  normalize_unit_sphere(W, U);
  return U;
}

}  // namespace qloss
