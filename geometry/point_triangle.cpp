// point_triangle.cpp: closest point on a triangle: projection when inside, else the nearest of
// the three edges (see point_triangle.h).
#include "geometry/point_triangle.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace qloss {
namespace {

using Row = Eigen::RowVector3d;

TrianglePoint at(const Row& p, const Row& q) { return {q, (p - q).squaredNorm()}; }

// The nearest point of the three edges, ties to the first of ab, bc, ca.
TrianglePoint closest_on_edges(const Row& p, const Row& a, const Row& b, const Row& c) {
  TrianglePoint best = at(p, point_segment_closest(p, a, b));
  for (const TrianglePoint& e : {at(p, point_segment_closest(p, b, c)), at(p, point_segment_closest(p, c, a))})
    if (e.sq_distance < best.sq_distance) best = e;
  return best;
}

// Whether p projects into the face: on the inner side of all three edges (n is the face
// normal), and within the span of the longest edge (u, u + edge); the whole triangle projects
// onto that edge, as both of its end angles are acute. The second test rejects points beyond a
// sliver's tip, where the three edge lines nearly coincide and the side tests are decided by
// rounding.
bool projects_inside(const Row& p, const Row& a, const Row& b, const Row& c, const Row& n, const Row& u,
                     const Row& edge) {
  if (!((b - a).cross(p - a).dot(n) >= 0.0 && (c - b).cross(p - b).dot(n) >= 0.0 &&
        (a - c).cross(p - c).dot(n) >= 0.0))
    return false;
  const double t = (p - u).dot(edge);
  return t >= 0.0 && t <= edge.squaredNorm();
}

}  // namespace

Row point_segment_closest(const Row& p, const Row& a, const Row& b) {
  const Row ab = b - a;
  const double length2 = ab.squaredNorm();
  if (!(length2 > 0.0)) return a;
  const double t = std::clamp((p - a).dot(ab) / length2, 0.0, 1.0);
  return a + t * ab;
}

TrianglePoint point_triangle_closest(const Row& p, const Row& a, const Row& b, const Row& c) {
  // The longest edge (u, u + edge): its direction is the best-known line of the triangle.
  const Row* corners[3] = {&a, &b, &c};
  int longest = 0;
  double longest2 = -1.0;
  for (int k = 0; k < 3; ++k) {
    const double length2 = (*corners[(k + 1) % 3] - *corners[k]).squaredNorm();
    if (length2 > longest2) longest = k, longest2 = length2;
  }
  const Row& u = *corners[longest];
  const Row edge = *corners[(longest + 1) % 3] - u;
  if (!(longest2 > 0.0)) return at(p, a);  // all three corners coincide
  // On a sliver, ab×ac carries a rounding error of about ε|ab||ac| in any direction; the part
  // along the longest edge would tilt the plane about the sliver's width, so it is removed.
  Row n = (b - a).cross(c - a);
  n -= (n.dot(edge) / longest2) * edge;
  const double length = n.norm();
  if (length > 0.0 && std::isfinite(length) && projects_inside(p, a, b, c, n, u, edge)) {
    const Row unit = n / length;
    return at(p, p - (p - a).dot(unit) * unit);
  }
  return closest_on_edges(p, a, b, c);
}

}  // namespace qloss
