// parts_profile.cpp: arcs, circles, rounded polygons and resampling of 2D loops.
#include "geometry/parts/parts_profile.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace qloss {

namespace {

// Segments for an arc of `sweep` radians: about `spacing` long, 24 to 128 per full turn.
int arc_segments(double radius, double sweep, double spacing) {
  const double turns = std::abs(sweep) / (2.0 * M_PI);
  const double by_spacing = std::ceil(radius * std::abs(sweep) / spacing);
  const double lo = std::ceil(24.0 * turns), hi = std::ceil(128.0 * turns);
  return std::max(1, int(std::clamp(by_spacing, lo, hi)));
}

Eigen::Vector2d polar(const Eigen::Vector2d& center, double radius, double angle) {
  return center + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
}

// Appends the arc around `center` from angle a0 to a1 (radians; a1 < a0 runs clockwise), both
// end points included.
void append_arc(const Eigen::Vector2d& center, double radius, double a0, double a1, double spacing,
                Polyline2& line) {
  const int n = arc_segments(radius, a1 - a0, spacing);
  for (int i = 0; i <= n; ++i) line.push_back(polar(center, radius, a0 + (a1 - a0) * i / n));
}

}  // namespace

Polyline2 circle_loop(const Eigen::Vector2d& center, double radius, double spacing) {
  const int n = arc_segments(radius, 2.0 * M_PI, spacing);
  Polyline2 loop;
  for (int i = 0; i < n; ++i) loop.push_back(polar(center, radius, 2.0 * M_PI * i / n));
  return loop;
}

Polyline2 rounded_polygon_loop(const Polyline2& corners, const std::vector<double>& radii, double spacing) {
  const size_t n = corners.size();
  QLOSS_CHECK(n >= 3 && radii.size() == n,
              "rounded_polygon_loop: expected at least 3 corners and one radius "
              "each, found ",
              n, " corners and ", radii.size(), " radii");
  // tangent[i]: how far corner i's arc starts before and ends after the corner along its edges.
  std::vector<double> tangent(n), turn(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d0 = (corners[i] - corners[(i + n - 1) % n]).normalized();
    const Eigen::Vector2d d1 = (corners[(i + 1) % n] - corners[i]).normalized();
    turn[i] = std::atan2(d0.x() * d1.y() - d0.y() * d1.x(), d0.dot(d1));  // > 0 turning left
    tangent[i] = radii[i] * std::tan(std::abs(turn[i]) / 2);
  }
  Polyline2 loop;
  auto push = [&](const Eigen::Vector2d& p) {
    if (loop.empty() || (p - loop.back()).norm() > 1e-12 * (p.norm() + 1)) loop.push_back(p);
  };
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d &p = corners[i], &next = corners[(i + 1) % n];
    QLOSS_CHECK(tangent[i] + tangent[(i + 1) % n] <= (next - p).norm() * (1 + 1e-12),
                "rounded_polygon_loop: the arcs at corners ", i, " and ", (i + 1) % n,
                " overlap on their edge");
    if (radii[i] == 0) {
      push(p);
      continue;
    }
    const Eigen::Vector2d d0 = (p - corners[(i + n - 1) % n]).normalized();
    const Eigen::Vector2d start = p - tangent[i] * d0;
    // The center is on the inside of the turn: left of the incoming edge for a left turn.
    const Eigen::Vector2d center =
        start + (turn[i] > 0 ? radii[i] : -radii[i]) * Eigen::Vector2d(-d0.y(), d0.x());
    const double a0 = std::atan2(start.y() - center.y(), start.x() - center.x());
    Polyline2 arc;
    append_arc(center, radii[i], a0, a0 + turn[i], spacing, arc);
    // The tangent points exactly on the edges, so points resampled there stay collinear.
    arc.front() = start;
    arc.back() = p + tangent[i] * (next - p).normalized();
    for (const Eigen::Vector2d& q : arc) push(q);
  }
  if ((loop.front() - loop.back()).norm() <= 1e-12 * (loop.front().norm() + 1)) loop.pop_back();
  return loop;
}

Polyline2 reversed(Polyline2 loop) {
  std::reverse(loop.begin(), loop.end());
  return loop;
}

double loop_area(const Polyline2& loop) {
  double twice = 0;  // shoelace formula
  for (size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector2d& a = loop[i];
    const Eigen::Vector2d& b = loop[(i + 1) % loop.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

double loop_length(const Polyline2& loop) {
  double length = 0;
  for (size_t i = 0; i < loop.size(); ++i) length += (loop[(i + 1) % loop.size()] - loop[i]).norm();
  return length;
}

Polyline2 resample_polyline(const Polyline2& line, double spacing, bool closed) {
  QLOSS_CHECK(spacing > 0, "resample_polyline: expected a positive spacing, found ", spacing);
  Polyline2 out;
  const size_t segments = closed ? line.size() : line.size() - 1;
  for (size_t i = 0; i < line.size(); ++i) {
    out.push_back(line[i]);
    if (i >= segments) break;
    const Eigen::Vector2d &a = line[i], &b = line[(i + 1) % line.size()];
    // The 1e-9 keeps a segment of exactly k spacings from getting a (k+1)-th piece by rounding.
    const int pieces = std::max(1, int(std::ceil((b - a).norm() / spacing - 1e-9)));
    for (int k = 1; k < pieces; ++k) out.push_back(a + (b - a) * (double(k) / pieces));
  }
  return out;
}

}  // namespace qloss
