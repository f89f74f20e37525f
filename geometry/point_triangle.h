// point_triangle.h: the point of a triangle closest to a given point.
//
// Ericson, Real-Time Collision Detection (2005), §5.1.5 partitions space into the Voronoi
// regions of the face, the three edges and the three vertices. We decide between "the face"
// and "the boundary" with the three edge-side tests ((c-b)×(p-b))·n >= 0 etc.: inside, the
// answer is the projection onto the plane; outside, it is the nearest point of the three edge
// segments (which covers the six edge and vertex regions). Ericson's faster formulation tests
// the regions with products of dot products (d1·d4 - d3·d2, ...); on slivers those cancel
// catastrophically and can pick a far vertex for a point lying in the triangle, which the
// tests in tests/geometry/test_point_triangle.cpp catch. Here every wrong decision caused by
// rounding moves the answer by about ε · (the triangle's size). Degenerate triangles (a
// repeated corner, collinear corners) have no plane and are handled as their three segments.
#pragma once
#include <Eigen/Core>

namespace qloss {

struct TrianglePoint {
  Eigen::RowVector3d point;  // closest point on the triangle
  double sq_distance = 0.0;  // |p - point|²
};

// Inputs: p the query point; a, b, c the triangle's corners (any shape, even degenerate).
TrianglePoint point_triangle_closest(const Eigen::RowVector3d& p, const Eigen::RowVector3d& a,
                                     const Eigen::RowVector3d& b, const Eigen::RowVector3d& c);

// The point of segment [a, b] closest to p (a when a = b).
Eigen::RowVector3d point_segment_closest(const Eigen::RowVector3d& p, const Eigen::RowVector3d& a,
                                         const Eigen::RowVector3d& b);

}  // namespace qloss
