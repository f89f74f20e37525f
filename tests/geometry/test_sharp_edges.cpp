// test_sharp_edges.cpp: the sharp-edge detector, its samples and the recall metrics on meshes
// whose answers are known (a cube, a torus, open and non-manifold sheets).
#include <doctest/doctest.h>

#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "geometry/sample_surface.h"
#include "geometry/sharp_edges.h"
#include "geometry/sharp_metrics.h"
#include "mesh_fixtures.h"

using namespace qloss;
using namespace qloss::test;

namespace {

// The side of a cylinder (radius 1, height 1, n segments): 2n vertices, 2n triangles, open.
void cylinder_side(int n, MatrixX3d& V, MatrixX3i& F) {
  V.resize(2 * n, 3);
  F.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    V.row(i) << std::cos(a), std::sin(a), 0.0;
    V.row(n + i) << std::cos(a), std::sin(a), 1.0;
    const int j = (i + 1) % n;
    F.row(2 * i) << i, j, n + j;
    F.row(2 * i + 1) << i, n + j, n + i;
  }
}

}  // namespace

TEST_CASE("sharp edges: a cube has 12 at 90 degrees and 8 corners, whatever its orientation") {
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  const SharpEdges s = sharp_edges(V, F);
  REQUIRE(s.E.rows() == 12);
  for (Eigen::Index e = 0; e < 12; ++e) {
    CHECK(s.E(e, 0) < s.E(e, 1));
    CHECK((V.row(s.E(e, 0)) - V.row(s.E(e, 1))).norm() == doctest::Approx(1.0));  // a cube edge, no diagonal
    CHECK(s.faces(e) == 2);
    CHECK(s.angle_deg(e) == doctest::Approx(90.0));
    if (e > 0) CHECK((s.E(e - 1, 0) < s.E(e, 0) || (s.E(e - 1, 0) == s.E(e, 0) && s.E(e - 1, 1) < s.E(e, 1))));
  }
  CHECK(s.corners == Eigen::VectorXi::LinSpaced(8, 0, 7));
  // The threshold is inclusive; above 90 nothing is sharp.
  CHECK(sharp_edges(V, F, {.angle_deg = 90.0}).E.rows() == 12);
  CHECK(sharp_edges(V, F, {.angle_deg = 90.5}).E.rows() == 0);
  CHECK(sharp_edges(V, F, {.angle_deg = 90.5}).corners.size() == 0);
  // One face turned over: its diagonal still joins two coplanar faces, so nothing changes.
  MatrixX3i G = F;
  std::swap(G(0, 1), G(0, 2));
  const SharpEdges t = sharp_edges(V, G);
  CHECK(t.E == s.E);
  CHECK(t.angle_deg.isApprox(s.angle_deg));
}

TEST_CASE("sharp edges: zero-area faces are left out") {
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  MatrixX3d W(9, 3);
  W << V, 0.5 * (V.row(0) + V.row(1));  // the midpoint of the edge 0-1
  MatrixX3i G(13, 3);
  G << F, 0, 8, 1;                      // a zero-area face along it
  const SharpEdges s = sharp_edges(W, G);
  CHECK(s.E == sharp_edges(V, F).E);    // no boundary edges 0-8, 8-1, and 0-1 keeps its two faces
  CHECK(s.faces.maxCoeff() == 2);
}

TEST_CASE("sharp edges: boundary and non-manifold edges count as sharp unless switched off") {
  MatrixX3d V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  MatrixX3i one(1, 3);
  one << 0, 1, 2;
  const SharpEdges open = sharp_edges(V, one);
  CHECK(open.E.rows() == 3);
  CHECK(open.faces == Eigen::VectorXi::Ones(3));
  CHECK(open.angle_deg.array().isNaN().all());
  CHECK(open.corners.size() == 0);  // each vertex has two sharp edges
  CHECK(sharp_edges(V, one, {.boundary = false}).E.rows() == 0);
  // Three flat-ish sheets on the edge 0-1: two coplanar (angle 0 between them) and one upright.
  MatrixX3i three(3, 3);
  three << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  const SharpEdges fan = sharp_edges(V, three, {.boundary = false});
  REQUIRE(fan.E.rows() == 1);
  CHECK(fan.E(0, 0) == 0);
  CHECK(fan.E(0, 1) == 1);
  CHECK(fan.faces(0) == 3);
  CHECK(std::isnan(fan.angle_deg(0)));
  CHECK(sharp_edges(V, three, {.boundary = false, .non_manifold = false}).E.rows() == 0);
  CHECK_THROWS_AS(sharp_edges(V, one, {.angle_deg = 0.0}), Error);
  CHECK_THROWS_AS(sharp_edges(V, one, {.angle_deg = 181.0}), Error);
  MatrixX3i bad(1, 3);
  bad << 0, 1, 5;
  CHECK_THROWS_AS(sharp_edges(V, bad), Error);
}

TEST_CASE("sharp edges: finely tessellated curved surfaces have none at 30 degrees") {
  MatrixX3d V;
  MatrixX3i F;
  torus(48, 16, 0.6, 0.2, V, F);  // 22.5 degrees between rings of the tube, 7.5 around the axis
  CHECK(sharp_edges(V, F).E.rows() == 0);
  const SharpEdges rings = sharp_edges(V, F, {.angle_deg = 20.0});
  CHECK(rings.E.rows() == 48 * 16);
  CHECK(rings.angle_deg.minCoeff() > 22.0);
  CHECK(rings.angle_deg.maxCoeff() < 23.0);
  CHECK(rings.corners.size() == 0);
  cylinder_side(32, V, F);  // 11.25 degrees between segments; the two rims are boundaries
  CHECK(sharp_edges(V, F, {.boundary = false}).E.rows() == 0);
  const SharpEdges rims = sharp_edges(V, F);
  CHECK(rims.E.rows() == 64);
  CHECK(rims.faces.maxCoeff() == 1);
}

TEST_CASE("sharp edges: ceil(length / spacing) samples at segment midpoints, and the corners") {
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  const SharpEdges s = sharp_edges(V, F);
  const SharpSamples a = sharp_edge_samples(V, s, 0.3);
  CHECK(a.points.rows() == 12 * 4);  // ceil(1 / 0.3) = 4
  CHECK(a.corners == V);
  const SharpSamples b = sharp_edge_samples(V, s, 0.5);
  REQUIRE(b.points.rows() == 24);
  for (Eigen::Index e = 0; e < 12; ++e) {
    const Eigen::RowVector3d p = V.row(s.E(e, 0)), q = V.row(s.E(e, 1));
    CHECK(b.edge(2 * e) == e);
    CHECK(b.edge(2 * e + 1) == e);
    CHECK((b.points.row(2 * e) - (0.75 * p + 0.25 * q)).norm() < 1e-15);
    CHECK((b.points.row(2 * e + 1) - (0.25 * p + 0.75 * q)).norm() < 1e-15);
  }
  CHECK(sharp_edge_samples(V, s, 10.0).points.rows() == 12);  // at least one per edge
  CHECK(sharp_edge_samples(V, s, 1e-3).points.rows() == 12 * 1000);
  CHECK(bounding_box_diagonal(V) == doctest::Approx(std::sqrt(3.0)));
  CHECK_THROWS_AS(sharp_edge_samples(V, s, 0.0), Error);
}

TEST_CASE("sharp metrics: recall 1 on the samples themselves, 0 far away, exact between the thresholds") {
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  const SharpSamples s = sharp_edge_samples(V, sharp_edges(V, F), 0.005 * std::sqrt(3.0));
  const double diagonal = bounding_box_diagonal(V);
  MatrixX3d P(s.points.rows() + 8, 3);
  P << s.points, s.corners;
  SharpMetrics m = sharp_metrics(P, s, diagonal);
  CHECK(m.edge_recall_1pct == 1.0);
  CHECK(m.edge_recall_2pct == 1.0);
  CHECK(m.edge_distance_mean == 0.0);
  CHECK(m.edge_distance_max == 0.0);
  CHECK(m.corner_recall_1pct == 1.0);
  CHECK(m.corner_recall_2pct == 1.0);
  m = sharp_metrics(P.array() + 10.0, s, diagonal);
  CHECK(m.edge_recall_2pct == 0.0);
  CHECK(m.corner_recall_2pct == 0.0);
  CHECK(m.edge_distance_mean > 9.0);
  // Every point moved by 1.5% of the diagonal (the samples are far apart compared with that, so
  // each one's nearest point is its own copy): missed at 1%, recalled at 2%.
  const double d = 0.015 * diagonal;
  const SharpSamples c = sharp_edge_samples(V, sharp_edges(V, F), 1.0);
  m = sharp_metrics(c.points.rowwise() + Eigen::RowVector3d(0, 0, d), c, diagonal);
  CHECK(m.edge_recall_1pct == 0.0);
  CHECK(m.edge_recall_2pct == 1.0);
  CHECK(m.edge_distance_mean == doctest::Approx(d));
  CHECK(m.edge_distance_max == doctest::Approx(d));
  CHECK(m.corner_recall_1pct == 0.0);  // the corners are 0.5 from the edge midpoints
  // Random points on the surface: the recall grows with τ.
  Rng rng(7, 0);
  MatrixX3d Q;
  Eigen::VectorXi face;
  sample_surface(V, F, 3000, rng, Q, face);
  m = sharp_metrics(Q, s, diagonal);
  CHECK(m.edge_recall_1pct > 0.0);
  CHECK(m.edge_recall_1pct < m.edge_recall_2pct);
  CHECK(m.edge_recall_2pct < 1.0);
  const Eigen::VectorXd dist = nearest_distances(Q, s.points);
  double last = 0.0;
  for (double tau = 0.001; tau < 0.2; tau *= 1.5) {
    const double r = fraction_below(dist, tau);
    CHECK(r >= last);
    last = r;
  }
  CHECK(last == 1.0);
  CHECK(fraction_below(dist, 0.01 * diagonal) == m.edge_recall_1pct);
}

TEST_CASE("sharp metrics: NaN without sharp edges or without corners") {
  MatrixX3d V;
  MatrixX3i F;
  torus(48, 16, 0.6, 0.2, V, F);
  const SharpMetrics none = sharp_metrics(V, sharp_edge_samples(V, sharp_edges(V, F), 0.01), 1.7);
  CHECK(std::isnan(none.edge_recall_1pct));
  CHECK(std::isnan(none.edge_recall_2pct));
  CHECK(std::isnan(none.edge_distance_mean));
  CHECK(std::isnan(none.edge_distance_max));
  CHECK(std::isnan(none.corner_recall_1pct));
  MatrixX3d T(3, 3);
  T << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  MatrixX3i one(1, 3);
  one << 0, 1, 2;
  const SharpSamples open = sharp_edge_samples(T, sharp_edges(T, one), 0.1);
  const SharpMetrics edges_only = sharp_metrics(open.points, open, 1.4);
  CHECK(edges_only.edge_recall_1pct == 1.0);
  CHECK(std::isnan(edges_only.corner_recall_1pct));
  CHECK(std::isnan(edges_only.corner_recall_2pct));
  CHECK_THROWS_AS(sharp_metrics(MatrixX3d(0, 3), sharp_edge_samples(T, sharp_edges(T, one), 0.1), 1.4), Error);
}
