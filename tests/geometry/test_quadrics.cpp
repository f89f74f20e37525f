// test_quadrics.cpp: face planes and vertex quadrics, checked by their defining properties.
//
// A vertex lies on the planes of all its faces, so its quadric error vᵀQv is 0; Q is a sum of
// outer products p pᵀ, so it is symmetric positive semi-definite; and xᵀQx is the sum of
// squared distances from x to the incident planes, computed here face by face.
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>

#include "geometry/adjacency.h"
#include "geometry/quadrics.h"
#include "geometry/read_mesh.h"
#include "mesh_fixtures.h"
#include "tests/test_util.h"

using namespace qloss;
using namespace qloss::test;

namespace {

using Matrix4d = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

void check_quadrics(const MatrixX3d& V, const MatrixX3i& F) {
  const MatrixX4d P = face_planes(V, F);
  const MatrixX16d Q = vertex_quadrics(V, F);
  REQUIRE(Q.rows() == V.rows());
  const auto faces_of = vertex_faces(F, V.rows());
  const double scale = V.cwiseAbs().maxCoeff();
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const Matrix4d q = Eigen::Map<const Matrix4d>(Q.row(v).data());
    const Eigen::Vector4d x(V(v, 0), V(v, 1), V(v, 2), 1.0);
    CHECK(std::abs(x.dot(q * x)) <= 1e-12 * scale * scale * double(faces_of[v].size()));
    CHECK((q - q.transpose()).cwiseAbs().maxCoeff() == 0.0);
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(q).eigenvalues().minCoeff() >= -1e-12 * (1 + q.norm()));
    // At another point, the sum of squared distances to the incident planes.
    const Eigen::Vector4d y(V(v, 0) + 0.3, V(v, 1) - 0.2, V(v, 2) + 0.1, 1.0);
    double sum = 0.0;
    for (const int f : faces_of[v]) sum += std::pow(P.row(f).dot(y.transpose()), 2);
    CHECK(y.dot(q * y) == doctest::Approx(sum).epsilon(1e-12));
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    CHECK(P.row(f).head<3>().norm() == doctest::Approx(1.0).epsilon(1e-14));
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector4d x(V(F(f, k), 0), V(F(f, k), 1), V(F(f, k), 2), 1.0);
      CHECK(std::abs(P.row(f).dot(x)) <= 1e-12 * (1 + scale));
    }
  }
}

}  // namespace

TEST_CASE("geometry: a vertex's quadric error on its own planes is 0, and Q is symmetric PSD") {
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  check_quadrics(V, F);
  torus(24, 12, 1.0, 0.3, V, F);
  check_quadrics(V, F);
  const std::string path = test::shared_path("data/abc/nitinagarwal__QuadricLoss/sample.obj");
  if (path.empty()) {
    MESSAGE("../shared/data/abc is absent: the ABC mesh part is skipped");
    return;
  }
  read_mesh(path, V, F);
  check_quadrics(V, F);
}

TEST_CASE("geometry: a zero-area face has a zero plane and adds nothing to the quadrics") {
  MatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0;
  MatrixX3i F(2, 3);
  F << 0, 1, 2, 0, 1, 3;  // the second face is collinear
  const MatrixX4d P = face_planes(V, F);
  CHECK(P.row(1).isZero(0));
  CHECK(P.row(0).isApprox(Eigen::RowVector4d(0, 0, 1, 0)));
  const MatrixX16d Q = vertex_quadrics(V, F);
  CHECK(Q.row(3).isZero(0));
  CHECK(Q(0, 10) == 1.0);  // n nᵀ of the z = 0 plane: only Q[2][2] = 1
}
