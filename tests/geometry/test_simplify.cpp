// test_simplify.cpp: simplify() on synthetic meshes whose answer is known.
#include <doctest/doctest.h>

#include "core/error.h"
#include "geometry/simplify.h"
#include "tests/geometry/mesh_fixtures.h"
#include "tests/geometry/simplify_test_meshes.h"

using namespace qloss;

namespace {

// The largest |coordinate| of a point of the cube's surface is 1.
double cube_surface_distance(const MatrixX3d& V) {
  double worst = 0.0;
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    worst = std::max(worst, std::abs(V.row(v).cwiseAbs().maxCoeff() - 1.0));
  return worst;
}

void check_closed_manifold(const MatrixX3i& F) {
  const test::EdgeCensus c = test::edge_census(F);
  CHECK(c.by_faces[1] == 0);
  CHECK(c.by_faces[3] == 0);
  CHECK(c.consistently_oriented);
}

}  // namespace

TEST_CASE("simplify: sphere reaches the exact count, stays closed, manifold and outward") {
  MatrixX3d V;
  MatrixX3i F;
  test::icosphere(4, V, F);  // 2562 vertices
  for (int target : {2561, 1000, 100, 12}) {
    CAPTURE(target);
    MatrixX3d Vs;
    MatrixX3i Fs;
    simplify(V, F, target, Vs, Fs);
    CHECK(Vs.rows() == target);
    CHECK(test::all_referenced(target, Fs));
    CHECK(Fs.rows() == 2 * target - 4);  // Euler: a closed genus-0 mesh
    check_closed_manifold(Fs);
    int inward = 0;
    for (Eigen::Index f = 0; f < Fs.rows(); ++f) {
      const Eigen::Vector3d centroid = (Vs.row(Fs(f, 0)) + Vs.row(Fs(f, 1)) + Vs.row(Fs(f, 2))) / 3;
      inward += test::face_normal(Vs, Fs, f).dot(centroid) <= 0.0;
    }
    CHECK(inward == 0);
  }
}

TEST_CASE("simplify: sphere error shrinks with the target and stays near the unit sphere") {
  MatrixX3d V;
  MatrixX3i F;
  test::icosphere(4, V, F);
  double previous = 1.0;
  for (int target : {100, 500, 2000}) {
    MatrixX3d Vs;
    MatrixX3i Fs;
    simplify(V, F, target, Vs, Fs);
    const double off = (Vs.rowwise().norm().array() - 1.0).abs().maxCoeff();
    CAPTURE(target);
    CHECK(off < previous);
    previous = off;
  }
  CHECK(previous < 1e-3);
}

TEST_CASE("simplify: a tessellated cube keeps its flat sides flat and its corners") {
  MatrixX3d V;
  MatrixX3i F;
  test::cube_grid(12, V, F);  // 866 vertices
  MatrixX3d Vs;
  MatrixX3i Fs;
  simplify(V, F, 60, Vs, Fs);
  REQUIRE(Vs.rows() == 60);
  CHECK(cube_surface_distance(Vs) < 1e-9);
  check_closed_manifold(Fs);
  // Every face lies in one side: its three corners share a coordinate of ±1.
  int crossing = 0;
  for (Eigen::Index f = 0; f < Fs.rows(); ++f) {
    bool in_side = false;
    for (int d = 0; d < 3; ++d)
      for (double s : {-1.0, 1.0}) {
        bool all = true;
        for (int k = 0; k < 3; ++k) all = all && std::abs(Vs(Fs(f, k), d) - s) < 1e-9;
        in_side = in_side || all;
      }
    crossing += !in_side;
  }
  CHECK(crossing == 0);
  // The 8 corners survive.
  int corners = 0;
  for (Eigen::Index v = 0; v < Vs.rows(); ++v)
    corners += (Vs.row(v).cwiseAbs().array() > 1.0 - 1e-9).all();
  CHECK(corners == 8);
}

TEST_CASE("simplify: an open grid keeps its boundary on the boundary lines") {
  for (double bump : {0.0, 0.2}) {
    CAPTURE(bump);
    MatrixX3d V;
    MatrixX3i F;
    test::open_grid(30, bump, V, F);  // 961 vertices, 120 on the boundary
    MatrixX3d Vs;
    MatrixX3i Fs;
    simplify(V, F, 150, Vs, Fs);
    REQUIRE(Vs.rows() == 150);
    const test::EdgeCensus c = test::edge_census(Fs);
    CHECK(c.by_faces[3] == 0);
    CHECK(c.consistently_oriented);
    // The output boundary is one loop whose vertices all lie on the square's sides.
    std::vector<char> on_boundary(Vs.rows(), 0);
    std::map<std::pair<int, int>, int> count;
    for (Eigen::Index f = 0; f < Fs.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = Fs(f, k), b = Fs(f, (k + 1) % 3);
        count[{std::min(a, b), std::max(a, b)}] += 1;
      }
    for (const auto& [e, n] : count)
      if (n == 1) on_boundary[e.first] = on_boundary[e.second] = 1;
    double worst = 0.0;
    for (Eigen::Index v = 0; v < Vs.rows(); ++v) {
      if (!on_boundary[v]) continue;
      const double x = Vs(v, 0), y = Vs(v, 1);
      const double side = std::min({std::abs(x), std::abs(1 - x), std::abs(y), std::abs(1 - y)});
      worst = std::max({worst, side, std::abs(Vs(v, 2))});
    }
    CHECK(worst < (bump == 0.0 ? 1e-12 : 1e-3));
    CHECK(c.by_faces[1] == std::count(on_boundary.begin(), on_boundary.end(), 1));
    int down = 0;
    for (Eigen::Index f = 0; f < Fs.rows(); ++f) down += test::face_normal(Vs, Fs, f).z() <= 0.0;
    CHECK(down == 0);
  }
}

TEST_CASE("simplify: a torus keeps its genus") {
  MatrixX3d V;
  MatrixX3i F;
  test::torus(40, 20, 1.0, 0.3, V, F);  // 800 vertices
  MatrixX3d Vs;
  MatrixX3i Fs;
  simplify(V, F, 100, Vs, Fs);
  REQUIRE(Vs.rows() == 100);
  check_closed_manifold(Fs);
  CHECK(Fs.rows() == 200);  // Euler characteristic 0: F = 2 V
  // No triangulated torus has fewer than 7 vertices: the link condition stops the collapses.
  CHECK_THROWS_AS(simplify(V, F, 6, Vs, Fs), Error);
}

TEST_CASE("simplify: the ends of a non-manifold edge stay where they are") {
  MatrixX3d V;
  MatrixX3i F;
  test::icosphere(2, V, F);  // 162 vertices
  // A fin on the edge (a, b) of face 0: that edge is now in 3 faces.
  const int a = F(0, 0), b = F(0, 1), w = static_cast<int>(V.rows());
  MatrixX3d Vf(V.rows() + 1, 3);
  Vf << V, 2.0 * V.row(a);
  MatrixX3i Ff(F.rows() + 1, 3);
  Ff << F, Eigen::RowVector3i(a, b, w);
  MatrixX3d Vs;
  MatrixX3i Fs;
  simplify(Vf, Ff, 60, Vs, Fs);
  REQUIRE(Vs.rows() == 60);
  CHECK(test::edge_census(Fs).by_faces[3] == 1);
  for (int kept : {a, b, w}) {
    bool found = false;
    for (Eigen::Index v = 0; v < Vs.rows(); ++v) found = found || Vs.row(v) == Vf.row(kept);
    CHECK(found);
  }
}

TEST_CASE("simplify: the same input gives bitwise the same output") {
  MatrixX3d V;
  MatrixX3i F;
  test::icosphere(3, V, F);
  MatrixX3d V1, V2;
  MatrixX3i F1, F2;
  simplify(V, F, 200, V1, F1);
  simplify(V, F, 200, V2, F2);
  CHECK(V1 == V2);
  CHECK(F1 == F2);
}

TEST_CASE("simplify: at the input's count the mesh passes through unchanged") {
  MatrixX3d V;
  MatrixX3i F;
  test::icosphere(2, V, F);
  MatrixX3d Vs;
  MatrixX3i Fs;
  simplify(V, F, static_cast<int>(V.rows()), Vs, Fs);
  CHECK(Vs == V);
  CHECK(Fs == F);
}

TEST_CASE("simplify: unreferenced vertices are dropped and do not count") {
  MatrixX3d V;
  MatrixX3i F;
  test::icosphere(2, V, F);  // 162 vertices
  MatrixX3d Vx(V.rows() + 2, 3);
  Vx << Eigen::RowVector3d(5, 5, 5), V, Eigen::RowVector3d(6, 6, 6);
  MatrixX3i Fx = F.array() + 1;
  MatrixX3d Vs;
  MatrixX3i Fs;
  simplify(Vx, Fx, 162, Vs, Fs);
  CHECK(Vs == V);
  CHECK(Fs == F);
  CHECK_THROWS_AS(simplify(Vx, Fx, 163, Vs, Fs), Error);
}

TEST_CASE("simplify: bad input throws with a message") {
  MatrixX3d V;
  MatrixX3i F;
  test::icosphere(1, V, F);
  MatrixX3d Vs;
  MatrixX3i Fs;
  MatrixX3i Fbad = F;
  Fbad(3, 1) = Fbad(3, 0);
  CHECK_THROWS_AS(simplify(V, Fbad, 20, Vs, Fs), Error);
  Fbad = F;
  Fbad(0, 0) = static_cast<int>(V.rows());
  CHECK_THROWS_AS(simplify(V, Fbad, 20, Vs, Fs), Error);
  // A tetrahedron cannot lose a vertex and stay a closed surface.
  MatrixX3d Vt;
  MatrixX3i Ft;
  test::tetrahedron(Vt, Ft);
  CHECK_THROWS_AS(simplify(Vt, Ft, 3, Vs, Fs), Error);
}
