// test_sampling_metrics.cpp: surface sampling, Metro distances and the point-set scores.
#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include "core/rng.h"
#include "geometry/aabb_tree.h"
#include "geometry/metro.h"
#include "geometry/normals.h"
#include "geometry/point_metrics.h"
#include "geometry/sample_surface.h"
#include "mesh_fixtures.h"

using namespace qloss;
using namespace qloss::test;

TEST_CASE("geometry: sample_surface is deterministic, on the surface and area-weighted") {
  MatrixX3d V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 3, 0, 0;
  MatrixX3i F(3, 3);
  F << 0, 1, 2,  // area 1/2
      3, 4, 2,   // area 3/2
      0, 1, 4;   // area 0: never sampled
  Rng rng(1, 2), same(1, 2);
  MatrixX3d P, Q;
  Eigen::VectorXi I, J;
  constexpr int n = 40000;
  sample_surface(V, F, n, rng, P, I);
  sample_surface(V, F, n, same, Q, J);
  CHECK(P == Q);
  CHECK(I == J);
  CHECK((I.array() == 2).count() == 0);
  const double first = double((I.array() == 0).count()) / n;
  CHECK(first == doctest::Approx(0.25).epsilon(0.04));  // 4 standard deviations ≈ 0.009
  Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::RowVector3d a = V.row(F(I(i), 0)), b = V.row(F(I(i), 1)), c = V.row(F(I(i), 2));
    const Eigen::RowVector3d e = (b - a).cross(c - a);
    CHECK(std::abs((P.row(i) - a).dot(e)) <= 1e-15 * e.norm());  // in the face's plane
    CHECK(P(i, 0) >= 0.0);
    CHECK(P(i, 1) >= 0.0);
    CHECK(P(i, 0) / 3.0 + P(i, 1) <= 1.0 + 1e-15);  // inside the union of the two triangles
    if (I(i) == 1) centroid += P.row(i);
  }
  centroid /= double((I.array() == 1).count());
  CHECK((centroid - Eigen::RowVector3d(1.0, 1.0 / 3.0, 0.0)).norm() < 0.02);
}

TEST_CASE("geometry: Metro(A, A) is 0 and Metro's Hausdorff distance is symmetric") {
  MatrixX3d V, W;
  MatrixX3i F, G;
  torus(40, 20, 1.0, 0.3, V, F);
  Rng rng(2, 0);
  const Metro same = metro(V, F, V, F, 20000, rng);
  CHECK(same.hausdorff < 1e-12);
  CHECK(same.a_to_b.mean < 1e-13);
  CHECK(same.b_to_a.rms < 1e-13);

  // A unit cube and the same cube moved by 0.1 along z: the farthest points are corners.
  unit_cube(V, F);
  W = V.rowwise() + Eigen::RowVector3d(0, 0, 0.1);
  const Metro ab = metro(V, F, W, F, 5000, rng), ba = metro(W, F, V, F, 5000, rng);
  CHECK(ab.hausdorff == doctest::Approx(0.1).epsilon(1e-12));
  CHECK(ab.hausdorff == ba.hausdorff);
  CHECK(ab.a_to_b.max == ba.b_to_a.max);
  CHECK(ab.a_to_b.mean < 0.1);
  CHECK(ab.a_to_b.rms <= ab.a_to_b.max);
  CHECK(ab.a_to_b.mean <= ab.a_to_b.rms);

  // A torus against a coarser one: the estimates agree both ways up to sampling.
  torus(40, 20, 1.0, 0.3, V, F);
  torus(12, 6, 1.0, 0.3, W, G);
  const Metro fine = metro(V, F, W, G, 20000, rng), coarse = metro(W, G, V, F, 20000, rng);
  CHECK(fine.hausdorff == doctest::Approx(coarse.hausdorff).epsilon(0.02));
  CHECK(fine.a_to_b.mean == doctest::Approx(coarse.b_to_a.mean).epsilon(0.05));
  CHECK(fine.hausdorff > 0.01);
}

TEST_CASE("geometry: point_cloud_to_mesh measures known offsets from a plane") {
  MatrixX3d V(4, 3);
  V << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0;
  MatrixX3i F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  MatrixX3d P(4, 3);
  P << 0, 0, 0.1, 0.5, 0.5, -0.3, 0.2, -0.1, 0, 2, 0, 0;  // the last is 1 from the edge x = 1
  const DistanceStats s = point_cloud_to_mesh(P, V, F);
  CHECK(s.max == doctest::Approx(1.0));
  CHECK(s.mean == doctest::Approx((0.1 + 0.3 + 0.0 + 1.0) / 4));
  CHECK(s.rms == doctest::Approx(std::sqrt((0.01 + 0.09 + 1.0) / 4)));
}

TEST_CASE("geometry: F-score and normal consistency on point sets with known answers") {
  MatrixX3d V;
  MatrixX3i F;
  torus(30, 15, 1.0, 0.3, V, F);
  Rng rng(9, 0);
  MatrixX3d P;
  Eigen::VectorXi I;
  sample_surface(V, F, 3000, rng, P, I);
  const FScore same = f_score(P, P, 1e-6);
  CHECK(same.precision == 1.0);
  CHECK(same.recall == 1.0);
  CHECK(same.f == 1.0);
  const MatrixX3d moved = P.rowwise() + Eigen::RowVector3d(0, 0, 5);
  CHECK(f_score(moved, P, 1.0).f == 0.0);

  // Half of the prediction is the reference, half is far away: precision 1/2, recall 1.
  MatrixX3d half(2 * P.rows(), 3);
  half << P, moved;
  const FScore h = f_score(half, P, 1e-6);
  CHECK(h.precision == 0.5);
  CHECK(h.recall == 1.0);
  CHECK(h.f == doctest::Approx(2.0 / 3.0));

  MatrixX3d N = face_normals(V, F)(I, Eigen::all);
  CHECK(normal_consistency(P, N, P, -N) == doctest::Approx(1.0));  // unoriented
  MatrixX3d perpendicular(P.rows(), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) perpendicular.row(i) = N.row(i).cross(Eigen::RowVector3d(0.3, 0.5, 0.8)).normalized();
  CHECK(normal_consistency(P, N, P, perpendicular) < 1e-12);
}
