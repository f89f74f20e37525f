// test_nearest.cpp: AabbTree and KdTree against brute force, and their speed.
//
// The trees must return exactly what a loop over all faces (points) returns with the same
// tie rule (lowest index), bit for bit, including for batch queries at any thread count.
#include <doctest/doctest.h>

#include <chrono>

#include "core/parallel.h"
#include "core/rng.h"
#include "geometry/aabb_tree.h"
#include "geometry/kd_tree.h"
#include "geometry/point_triangle.h"
#include "geometry/sample_surface.h"
#include "mesh_fixtures.h"

using namespace qloss;
using namespace qloss::test;

namespace {

MeshPoint brute_force_closest(const MatrixX3d& V, const MatrixX3i& F, const Eigen::RowVector3d& p) {
  MeshPoint best;
  best.sq_distance = INFINITY;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const TrianglePoint t = point_triangle_closest(p, V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2)));
    if (t.sq_distance < best.sq_distance) best = {int(f), t.point, t.sq_distance};
  }
  return best;
}

MatrixX3d random_points(Rng& rng, Eigen::Index n, double scale) {
  MatrixX3d P(n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) P(i, c) = scale * (2.0 * rng.uniform_double() - 1.0);
  return P;
}

// A triangle soup with slivers, repeated faces (exact ties) and degenerate faces.
void awkward_soup(Rng& rng, MatrixX3d& V, MatrixX3i& F) {
  V = random_points(rng, 300, 1.0);
  for (Eigen::Index i = 200; i < 300; ++i) V.row(i) = V.row(i - 200) + 1e-9 * V.row(i - 100);  // near-copies
  F.resize(400, 3);
  for (Eigen::Index f = 0; f < 400; ++f)
    F.row(f) << int(rng.below(300)), int(rng.below(300)), int(rng.below(300));
  F.row(7) = F.row(3);                          // the same face twice: ties go to face 3
  F.row(11) << F(5, 1), F(5, 2), F(5, 0);       // a rotated copy
  F.row(13) << 17, 17, 17;                      // a point
}

}  // namespace

TEST_CASE("geometry: AabbTree matches brute force over all faces") {
  Rng rng(3, 0);
  MatrixX3d V;
  MatrixX3i F;
  for (int mesh = 0; mesh < 2; ++mesh) {
    if (mesh == 0) torus(30, 15, 1.0, 0.3, V, F);
    else awkward_soup(rng, V, F);
    const AabbTree tree(V, F);
    MatrixX3d P = random_points(rng, 600, 1.5);
    P.topRows(3) = V.topRows(3);  // queries at vertices: many faces at distance 0
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const MeshPoint fast = tree.closest(P.row(i)), slow = brute_force_closest(V, F, P.row(i));
      CAPTURE(i);
      CHECK(fast.face == slow.face);
      CHECK(fast.sq_distance == slow.sq_distance);
      CHECK(fast.point == slow.point);
    }
  }
}

TEST_CASE("geometry: batch tree queries are the same at any thread count") {
  Rng rng(4, 0);
  MatrixX3d V;
  MatrixX3i F;
  torus(40, 20, 1.0, 0.3, V, F);
  const AabbTree tree(V, F);
  const KdTree points(V);
  const MatrixX3d P = random_points(rng, 5000, 1.5);
  const int threads = num_threads();
  Eigen::VectorXd d1, d2, k1, k2;
  Eigen::VectorXi f1, f2, i1, i2;
  MatrixX3d c1, c2;
  set_num_threads(1);
  tree.closest(P, d1, f1, c1);
  points.nearest(P, i1, k1);
  set_num_threads(std::max(2, threads));
  tree.closest(P, d2, f2, c2);
  points.nearest(P, i2, k2);
  set_num_threads(threads);
  CHECK(d1 == d2);
  CHECK(f1 == f2);
  CHECK(c1 == c2);
  CHECK(i1 == i2);
  CHECK(k1 == k2);
  for (Eigen::Index i = 0; i < P.rows(); i += 97) CHECK(tree.closest(P.row(i)).sq_distance == d1(i));
}

TEST_CASE("geometry: KdTree matches brute force, ties to the lowest index") {
  Rng rng(5, 0);
  MatrixX3d P = random_points(rng, 2000, 1.0);
  for (Eigen::Index i = 0; i < 300; ++i) P(i, 2) = 0.25;  // many equal coordinates
  P.row(1500) = P.row(100);  // duplicates: the lower index must win
  P.row(1700) = P.row(100);
  const KdTree tree(P);
  MatrixX3d Q = random_points(rng, 1000, 1.2);
  Q.row(0) = P.row(1700);
  for (Eigen::Index q = 0; q < Q.rows(); ++q) {
    int best = -1;
    double best_d = INFINITY;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const double d = (P.row(i) - Q.row(q)).squaredNorm();
      if (d < best_d) best = int(i), best_d = d;
    }
    double d = 0.0;
    CHECK(tree.nearest(Q.row(q), d) == best);
    CHECK(d == best_d);
  }
  double d = 0.0;
  CHECK(tree.nearest(P.row(1700), d) == 100);
}

TEST_CASE("geometry: 1e5 AABB queries near a 20k-face mesh take well under a second") {
  MatrixX3d V;
  MatrixX3i F;
  torus(100, 100, 1.0, 0.3, V, F);
  REQUIRE(F.rows() == 20000);
  Rng rng(6, 0);
  MatrixX3d near, far = random_points(rng, 100000, 1.5);
  Eigen::VectorXi faces;
  sample_surface(V, F, 100000, rng, near, faces);
  near += 0.01 * random_points(rng, 100000, 1.0);
  auto start = std::chrono::steady_clock::now();
  const AabbTree tree(V, F);
  const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Eigen::VectorXd sq;
  MatrixX3d points;
  double seconds[2];
  for (int k = 0; k < 2; ++k) {
    start = std::chrono::steady_clock::now();
    tree.closest(k == 0 ? near : far, sq, faces, points);
    seconds[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  MESSAGE("AabbTree on ", F.rows(), " faces: build ", build * 1e3, " ms; 1e5 queries near the surface ",
          seconds[0] * 1e3, " ms, in the bounding box ", seconds[1] * 1e3, " ms (", num_threads(), " threads)");
  // Points near the surface are what the losses and Metro ask about; far points open more of
  // the tree (every face nearly as far as the nearest), so only their time is reported.
#if !defined(__SANITIZE_ADDRESS__)  // sanitizers make everything ~10 times slower
  CHECK(seconds[0] < 1.0);
#endif
}
