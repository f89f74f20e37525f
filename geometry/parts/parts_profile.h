// parts_profile.h: the 2D outlines that the part generator extrudes and revolves.
//
// A loop is a closed polyline whose last point joins its first (the first point is not
// repeated); an outline is counter-clockwise, a hole is a reversed (clockwise) outline. Arcs are
// sampled so that neighbouring points are about `spacing` apart, with 24 to 128 segments per
// full turn: fine enough to look round, never so fine that a tiny hole floods the mesh.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace qloss {

using Polyline2 = std::vector<Eigen::Vector2d>;  // #L points in the plane

// Counter-clockwise circle.
Polyline2 circle_loop(const Eigen::Vector2d& center, double radius, double spacing);

// The polygon through `corners` (counter-clockwise) with corner i rounded by an arc of radius
// radii[i] tangent to both of its edges (0 keeps the corner sharp). Works for convex and
// concave corners alike; the arcs' tangent points must fit on the edges. Neighbouring arcs that
// meet (a stadium's ends) share their meeting point.
Polyline2 rounded_polygon_loop(const Polyline2& corners, const std::vector<double>& radii, double spacing);

// The same loop traversed the other way (an outline turned into a hole).
Polyline2 reversed(Polyline2 loop);

// The signed area (> 0 for counter-clockwise) and the length of a closed loop.
double loop_area(const Polyline2& loop);
double loop_length(const Polyline2& loop);

// The polyline with points added on every segment longer than `spacing`, evenly, so that no
// segment is longer than `spacing`; original points kept in order. `closed` includes the
// segment from the last point back to the first.
Polyline2 resample_polyline(const Polyline2& line, double spacing, bool closed);

}  // namespace qloss
