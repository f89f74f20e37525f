// test_refine.cpp: refine() and resample_to_count() keep the surface and reach the count.
#include <doctest/doctest.h>

#include "geometry/aabb_tree.h"
#include "geometry/refine.h"
#include "geometry/resample_to_count.h"
#include "tests/geometry/simplify_test_meshes.h"

using namespace qloss;

namespace {

// The octahedron |x| + |y| + |z| = 1, outward.
void octahedron(MatrixX3d& V, MatrixX3i& F) {
  V.resize(6, 3);
  V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  F.resize(8, 3);
  F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
}

double total_area(const MatrixX3d& V, const MatrixX3i& F) {
  double area = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) area += 0.5 * test::face_normal(V, F, f).norm();
  return area;
}

}  // namespace

TEST_CASE("refine: an octahedron reaches the count with every vertex on its surface") {
  MatrixX3d V;
  MatrixX3i F;
  octahedron(V, F);
  MatrixX3d Vr;
  MatrixX3i Fr;
  refine(V, F, 1000, Vr, Fr);
  REQUIRE(Vr.rows() == 1000);
  CHECK(Vr.topRows(6) == V);
  CHECK((Vr.rowwise().lpNorm<1>().array() - 1.0).abs().maxCoeff() < 1e-15);
  CHECK(Fr.rows() == 2 * 1000 - 4);
  const test::EdgeCensus c = test::edge_census(Fr);
  CHECK(c.by_faces[1] == 0);
  CHECK(c.by_faces[3] == 0);
  CHECK(c.consistently_oriented);
  CHECK(total_area(Vr, Fr) == doctest::Approx(total_area(V, F)).epsilon(1e-12));
  // Every face keeps the orientation of the face it came from: outward.
  for (Eigen::Index f = 0; f < Fr.rows(); ++f)
    CHECK(test::face_normal(Vr, Fr, f).dot(Vr.row(Fr(f, 0)).transpose()) > 0.0);
}

TEST_CASE("refine: every new vertex lies on the original mesh") {
  MatrixX3d V;
  MatrixX3i F;
  test::icosphere(1, V, F);  // 42 vertices
  MatrixX3d Vr;
  MatrixX3i Fr;
  refine(V, F, 1500, Vr, Fr);
  REQUIRE(Vr.rows() == 1500);
  const AabbTree tree(V, F);
  double worst = 0.0;
  for (Eigen::Index v = 0; v < Vr.rows(); ++v)
    worst = std::max(worst, tree.closest(Vr.row(v)).sq_distance);
  CHECK(std::sqrt(worst) < 1e-14);
  CHECK(total_area(Vr, Fr) == doctest::Approx(total_area(V, F)).epsilon(1e-12));
}

TEST_CASE("refine: the longest edges go first, so edges end up nearly uniform") {
  MatrixX3d V;
  MatrixX3i F;
  octahedron(V, F);
  MatrixX3d Vr;
  MatrixX3i Fr;
  refine(V, F, 2000, Vr, Fr);
  double shortest = 1e9, longest = 0.0;
  for (Eigen::Index f = 0; f < Fr.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const double l = (Vr.row(Fr(f, k)) - Vr.row(Fr(f, (k + 1) % 3))).norm();
      shortest = std::min(shortest, l);
      longest = std::max(longest, l);
    }
  CHECK(longest / shortest < 4.0);
}

TEST_CASE("refine: an open grid keeps its boundary and a mesh at the count is copied") {
  MatrixX3d V;
  MatrixX3i F;
  test::open_grid(4, 0.0, V, F);  // 25 vertices
  MatrixX3d Vr;
  MatrixX3i Fr;
  refine(V, F, 300, Vr, Fr);
  REQUIRE(Vr.rows() == 300);
  CHECK(Vr.col(2).cwiseAbs().maxCoeff() == 0.0);
  CHECK(Vr.leftCols(2).minCoeff() >= 0.0);
  CHECK(Vr.leftCols(2).maxCoeff() <= 1.0);
  CHECK(total_area(Vr, Fr) == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(test::edge_census(Fr).consistently_oriented);
  refine(V, F, 25, Vr, Fr);
  CHECK(Vr == V);
  CHECK(Fr == F);
}

TEST_CASE("refine: resample_to_count gives exactly the count from below, at and above") {
  MatrixX3d V;
  MatrixX3i F;
  test::icosphere(3, V, F);  // 642 vertices
  for (int target : {2500, 642, 300}) {
    CAPTURE(target);
    MatrixX3d Vs;
    MatrixX3i Fs;
    resample_to_count(V, F, target, Vs, Fs);
    CHECK(Vs.rows() == target);
    CHECK(test::all_referenced(target, Fs));
    const test::EdgeCensus c = test::edge_census(Fs);
    CHECK(c.by_faces[1] == 0);
    CHECK(c.by_faces[3] == 0);
    CHECK(c.consistently_oriented);
  }
}
