// normalize_unit_sphere.cpp: bounding-box centre and largest radius (see normalize_unit_sphere.h).
#include "geometry/normalize_unit_sphere.h"

#include "core/error.h"

namespace qloss {

UnitSphere normalize_unit_sphere(const MatrixX3d& V, MatrixX3d& U) {
  QLOSS_CHECK(V.rows() > 0, "normalize_unit_sphere: expected at least one vertex");
  UnitSphere t;
  t.centre = 0.5 * (V.colwise().maxCoeff() + V.colwise().minCoeff());
  t.scale = (V.rowwise() - t.centre).rowwise().norm().maxCoeff();
  QLOSS_CHECK(t.scale > 0.0, "normalize_unit_sphere: expected vertices that are not all equal");
  U = (V.rowwise() - t.centre) / t.scale;
  return t;
}

}  // namespace qloss
