// test_point_triangle.cpp: closest point on a triangle, checked other ways.
//
// 1. Hand-computed answers in each of the 7 Voronoi regions.
// 2. Random triangles (generic, needles, collinear, repeated corners, a point): against dense
//    sampling of the triangle (an upper bound on the distance, within one grid step) and a
//    long double reference (projection when inside by barycentric coordinates, else the
//    nearest of the three segments).
// 3. Slivers of width 1e-1 .. 1e-16, where a long double reference is itself wrong: each is
//    built in its own frame (a = 0, b = (L, 0, 0), c = (tL, w, 0)), where the exact answer is a
//    2D problem in which the width is exact, then moved by a random rotation and translation.
//    The distance is 1-Lipschitz in the corners, so rounding the moved corners changes the
//    answer by a few ε only. Queries lie in the sliver's plane (inside, just outside, beyond the
//    tips), above it, and anywhere.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/rng.h"
#include "geometry/point_triangle.h"

using namespace qloss;
using Row = Eigen::RowVector3d;

namespace {

using RowL = Eigen::Matrix<long double, 1, 3>;
using Row2L = Eigen::Matrix<long double, 1, 2>;

template <class R>
R segment_closest(const R& p, const R& a, const R& b) {
  const R ab = b - a;
  const long double l2 = ab.squaredNorm();
  if (l2 == 0) return a;
  return a + std::clamp((p - a).dot(ab) / l2, 0.0L, 1.0L) * ab;
}

// Long double reference distance from p to triangle abc.
long double reference_distance(const Row& p_, const Row& a_, const Row& b_, const Row& c_) {
  const RowL p = p_.cast<long double>(), a = a_.cast<long double>(), b = b_.cast<long double>(),
             c = c_.cast<long double>();
  long double best = std::min({(p - segment_closest(p, a, b)).norm(), (p - segment_closest(p, b, c)).norm(),
                               (p - segment_closest(p, c, a)).norm()});
  const RowL n = (b - a).cross(c - a);
  const long double n2 = n.squaredNorm();
  if (n2 > 0) {
    const RowL q = p - ((p - a).dot(n) / n2) * n;  // projection onto the plane
    const long double u = (b - q).cross(c - q).dot(n) / n2, v = (c - q).cross(a - q).dot(n) / n2;
    if (u >= 0 && v >= 0 && 1 - u - v >= 0) best = std::min(best, (p - q).norm());
  }
  return best;
}

Row random_point(Rng& rng, double scale) {
  return Row(rng.uniform_double() - 0.5, rng.uniform_double() - 0.5, rng.uniform_double() - 0.5) * scale;
}

double log_uniform(Rng& rng, double lo_exp, double hi_exp) {
  return std::pow(10.0, lo_exp + (hi_exp - lo_exp) * rng.uniform_double());
}

// A random triangle that is generic (kind 0) or degenerate in one of several ways.
void random_triangle(Rng& rng, int kind, Row& a, Row& b, Row& c) {
  a = random_point(rng, 2.0);
  b = random_point(rng, 2.0);
  const double t = rng.uniform_double();
  switch (kind) {
    case 0: c = random_point(rng, 2.0); break;                           // generic
    case 1: c = a + log_uniform(rng, -16, -1) * random_point(rng, 1.0); break;  // needle
    case 2: c = a + (1.0 + t) * (b - a); break;                          // collinear
    case 3: c = a; break;                                                // repeated corner
    default: b = a; c = a; break;                                        // a point
  }
}

// Distance from q to the 2D triangle (0,0), (L,0), (tL,w) with w > 0 (counter-clockwise).
long double sliver_distance_2d(const Row2L& q, long double L, long double t, long double w) {
  const Row2L a(0, 0), b(L, 0), c(t * L, w);
  const auto side = [&](const Row2L& u, const Row2L& v) {  // >= 0 on the inner side of u -> v
    return (v[0] - u[0]) * (q[1] - u[1]) - (v[1] - u[1]) * (q[0] - u[0]);
  };
  if (side(a, b) >= 0 && side(b, c) >= 0 && side(c, a) >= 0) return 0;
  return std::min({(q - segment_closest(q, a, b)).norm(), (q - segment_closest(q, b, c)).norm(),
                   (q - segment_closest(q, c, a)).norm()});
}

}  // namespace

TEST_CASE("geometry: point_triangle_closest in each Voronoi region of a right triangle") {
  const Row a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  struct Case {
    Row p, closest;
  };
  const Case cases[] = {
      {Row(-1, -1, 1), a},                  // vertex a
      {Row(3, -1, -1), b},                  // vertex b
      {Row(-1, 3, 2), c},                   // vertex c
      {Row(1, -1, 1), Row(1, 0, 0)},        // edge ab
      {Row(-1, 1, -1), Row(0, 1, 0)},       // edge ac
      {Row(2, 2, 1), Row(1, 1, 0)},         // edge bc
      {Row(0.5, 0.5, 3), Row(0.5, 0.5, 0)}  // face
  };
  for (const Case& k : cases) {
    const TrianglePoint q = point_triangle_closest(k.p, a, b, c);
    CHECK((q.point - k.closest).norm() < 1e-15);
    CHECK(q.sq_distance == doctest::Approx((k.p - k.closest).squaredNorm()).epsilon(1e-15));
  }
}

TEST_CASE("geometry: point_triangle_closest matches dense sampling and a long double reference") {
  Rng rng(7, 1);
  constexpr int kGrid = 120;  // barycentric grid steps per edge for the brute force
  for (int trial = 0; trial < 1000; ++trial) {
    Row a, b, c;
    random_triangle(rng, trial % 5, a, b, c);
    // Queries anywhere, near a corner, and in the triangle's plane.
    const double s = 2.0 * rng.uniform_double() - 0.5, t = 2.0 * rng.uniform_double() - 0.5;
    const Row p = trial % 3 == 0   ? Row(random_point(rng, 3.0))
                  : trial % 3 == 1 ? Row(a + random_point(rng, 0.1))
                                   : Row(a + s * (b - a) + t * (c - a));
    CAPTURE(trial);
    const TrianglePoint q = point_triangle_closest(p, a, b, c);
    const double d = std::sqrt(q.sq_distance);
    const double scale = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm(), (p - a).norm(), 1e-300});
    REQUIRE(std::isfinite(d));
    CHECK(std::abs((p - q.point).squaredNorm() - q.sq_distance) <= 1e-14 * scale * scale);
    CHECK(double(reference_distance(q.point, a, b, c)) <= 1e-14 * scale);  // the point is on the triangle
    CHECK(std::abs(d - double(reference_distance(p, a, b, c))) <= 1e-14 * scale);

    double grid = INFINITY;
    for (int i = 0; i <= kGrid; ++i)
      for (int j = 0; i + j <= kGrid; ++j) {
        const Row x = a + (double(i) / kGrid) * (b - a) + (double(j) / kGrid) * (c - a);
        grid = std::min(grid, (p - x).norm());
      }
    const double step = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / kGrid;
    CHECK(d <= grid + 1e-14 * scale);
    CHECK(grid <= d + step + 1e-14 * scale);
  }
}

TEST_CASE("geometry: point_triangle_closest on slivers of width down to 1e-16") {
  Rng rng(8, 2);
  double worst = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    const double L = 1.0 + rng.uniform_double(), t = 1.4 * rng.uniform_double() - 0.2;
    const double w = log_uniform(rng, -16, -1);
    // The query in the sliver's frame: near it in the plane, above it, or anywhere.
    const double x = L * (2.0 * rng.uniform_double() - 0.5);
    const double y = trial % 3 == 2 ? 2.0 * rng.uniform_double() - 1.0 : w * (6.0 * rng.uniform_double() - 3.0);
    const double h = trial % 3 == 0 ? 0.0 : log_uniform(rng, -16, 0) * (rng.uniform_double() - 0.5);
    const long double exact = std::hypot(sliver_distance_2d(Row2L(x, y), L, t, w), (long double)h);

    Eigen::Quaterniond rotation(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    rotation.normalize();
    const Eigen::Matrix3d R = rotation.toRotationMatrix();
    const Row shift = random_point(rng, 2.0);
    const auto place = [&](double u, double v, double z) { return Row((R * Eigen::Vector3d(u, v, z)).transpose() + shift); };
    const Row a = place(0, 0, 0), b = place(L, 0, 0), c = place(t * L, w, 0), p = place(x, y, h);

    const TrianglePoint q = point_triangle_closest(p, a, b, c);
    const double scale = 2.0 + L + std::abs(y);
    const double error = std::abs(std::sqrt(q.sq_distance) - double(exact)) / scale;
    worst = std::max(worst, error);
    CAPTURE(trial);
    CHECK(error <= 1e-14);
    const Eigen::Vector3d local = R.transpose() * (q.point - shift).transpose();  // the point is on the sliver
    CHECK(std::hypot(double(sliver_distance_2d(Row2L(local[0], local[1]), L, t, w)), local[2]) <= 1e-14 * scale);
  }
  MESSAGE("largest relative error on slivers: ", worst);
}
