// parts_extruded.cpp: the extruded kinds: plates, L and T brackets, slotted bars, hex nuts and
// spur gears, each a 2D outline with holes swept straight up (extrude_loops).
//
// Every size below is drawn so that holes keep clear of each other and of the outline (a hole
// never gets closer than about a tenth of its cell to anything), so the loops are always valid
// input for triangulate_profile.
#include <algorithm>
#include <cmath>
#include <tuple>

#include "geometry/parts/parts_kinds.h"
#include "geometry/parts/parts_profile.h"
#include "geometry/parts/parts_solids.h"

namespace qloss {

namespace {

using Vec2 = Eigen::Vector2d;

// The 4 counter-clockwise corners of a rectangle with half sizes hx, hy turned by `angle`.
Polyline2 rectangle(const Vec2& center, double hx, double hy, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Polyline2 corners;
  for (const Vec2& q : {Vec2(hx, -hy), Vec2(hx, hy), Vec2(-hx, hy), Vec2(-hx, -hy)})
    corners.push_back(center + Vec2(c * q.x() - s * q.y(), s * q.x() + c * q.y()));
  return corners;
}

// A round hole, as the clockwise loop extrude_loops wants.
Polyline2 round_hole(const Vec2& center, double radius, double spacing) {
  return reversed(circle_loop(center, radius, spacing));
}

// `count` points evenly spaced on the segment from a to b, at the middles of equal cells.
std::vector<Vec2> along(const Vec2& a, const Vec2& b, int count) {
  std::vector<Vec2> points;
  for (int k = 0; k < count; ++k) points.push_back(a + (b - a) * ((k + 0.5) / count));
  return points;
}

// The corner radius at the end of a leg or bar, as a fraction of half its width: sharp (0),
// fully round (1) or in between, each a third of the time.
double leg_ends(Rng& rng) {
  const uint32_t style = rng.below(3);
  return style == 0 ? 0.0 : style == 1 ? 1.0 : draw(rng, 0.2, 0.6);
}

// How many holes of radius r fit in a row of length `length` (at least 3 r apart), up to `most`.
int holes_fitting(double length, double r, int most) { return std::clamp(int(length / (3 * r)), 0, most); }

}  // namespace

void plate_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  const double w = draw(rng, 1.6, 3.0), d = w * draw(rng, 0.4, 0.9), thickness = draw(rng, 0.08, 0.3);
  const int nx = pick(rng, 1, 4), ny = pick(rng, 1, 3);
  const double px = w / nx, py = d / ny, cell = std::min(px, py);
  const bool square = rng.below(3) == 0, diamond = rng.below(2) == 1;
  // A diamond (square turned 45 degrees) reaches sqrt 2 further: shrink it to stay in its cell.
  const double hole = draw(rng, 0.15, 0.3) * cell * (square && diamond ? 0.8 : 1.0);
  const double hole_round = square ? fillet_or_sharp(rng, hole, 0.5) : 0.0;
  const double corner = rng.below(2) ? draw(rng, 0.1, 0.7) * cell / 2 : 0.0;
  std::vector<Vec2> centers;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      if (rng.uniform() < 0.85f) centers.emplace_back(-w / 2 + px * (i + 0.5), -d / 2 + py * (j + 0.5));
  if (centers.empty()) centers.emplace_back(-w / 2 + px / 2, -d / 2 + py / 2);
  const LoopsAt loops = [=](double spacing) {
    std::vector<Polyline2> l = {
        rounded_polygon_loop(rectangle({0, 0}, w / 2, d / 2, 0), {corner, corner, corner, corner}, spacing)};
    for (const Vec2& c : centers)
      l.push_back(square ? reversed(rounded_polygon_loop(rectangle(c, hole, hole, diamond ? M_PI / 4 : 0),
                                                         std::vector<double>(4, hole_round), spacing))
                         : round_hole(c, hole, spacing));
    return l;
  };
  extrude_loops(loops, thickness, vertices, V, F);
}

void l_bracket_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  // Legs along +x (length a, width w1) and +y (length b, width w2) from the outer corner (0, 0).
  const double a = draw(rng, 1.4, 2.6), b = draw(rng, 1.2, 2.4), w1 = draw(rng, 0.35, 0.6),
               w2 = draw(rng, 0.35, 0.6);
  const double thickness = draw(rng, 0.08, 0.22), narrow = std::min(w1, w2);
  const double fillet = draw(rng, 0.1, 0.8) * narrow, outer = fillet_or_sharp(rng, narrow, 0.9);
  const double ends = leg_ends(rng);
  const double r = draw(rng, 0.2, 0.3) * narrow;
  const int nx = std::max(1, holes_fitting(a - w2, r, pick(rng, 1, 3)));
  const int ny = std::max(1, holes_fitting(b - w1, r, pick(rng, 1, 3)));
  const bool corner_hole = rng.below(2) == 1;
  std::vector<Vec2> centers = along({w2, w1 / 2}, {a, w1 / 2}, nx);
  for (const Vec2& c : along({w2 / 2, w1}, {w2 / 2, b}, ny)) centers.push_back(c);
  if (corner_hole) centers.emplace_back(w2 / 2, w1 / 2);
  const LoopsAt loops = [=](double spacing) {
    const Polyline2 corners = {{0, 0}, {a, 0}, {a, w1}, {w2, w1}, {w2, b}, {0, b}};
    const double e1 = ends * w1 / 2, e2 = ends * w2 / 2;
    std::vector<Polyline2> l = {rounded_polygon_loop(corners, {outer, e1, e1, fillet, e2, e2}, spacing)};
    for (const Vec2& c : centers) l.push_back(round_hole(c, r, spacing));
    return l;
  };
  extrude_loops(loops, thickness, vertices, V, F);
}

void t_bracket_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  // A bar along x (length w, width h) with a stem of width s and length len up its middle.
  const double w = draw(rng, 2.0, 3.2), h = draw(rng, 0.35, 0.6), s = draw(rng, 0.35, 0.6),
               len = draw(rng, 1.0, 2.2);
  const double thickness = draw(rng, 0.08, 0.22), narrow = std::min(h, s);
  const double fillet = draw(rng, 0.1, 0.6) * narrow, ends = leg_ends(rng);
  const double r = draw(rng, 0.2, 0.3) * narrow;
  const int nbar = std::max(1, holes_fitting(w, r, pick(rng, 2, 4))),
            nstem = holes_fitting(len, r, pick(rng, 0, 2));
  std::vector<Vec2> centers = along({-w / 2, h / 2}, {w / 2, h / 2}, nbar);
  for (const Vec2& c : along({0, h}, {0, h + len}, nstem)) centers.push_back(c);
  const LoopsAt loops = [=](double spacing) {
    const Polyline2 corners = {{-w / 2, 0},      {w / 2, 0},        {w / 2, h},  {s / 2, h},
                               {s / 2, h + len}, {-s / 2, h + len}, {-s / 2, h}, {-w / 2, h}};
    const double eb = ends * h / 2, es = ends * s / 2;
    std::vector<Polyline2> l = {
        rounded_polygon_loop(corners, {eb, eb, eb, fillet, es, es, fillet, eb}, spacing)};
    for (const Vec2& c : centers) l.push_back(round_hole(c, r, spacing));
    return l;
  };
  extrude_loops(loops, thickness, vertices, V, F);
}

void slotted_bar_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  // A bar along x with `n` features in equal cells: slots (stadiums) or round holes.
  const double len = draw(rng, 2.0, 4.0), w = draw(rng, 0.3, 0.7), thickness = draw(rng, 0.08, 0.35);
  const double end = leg_ends(rng) * w / 2;
  const int n = pick(rng, 1, std::max(1, int(len / (1.5 * w))));
  const double cell = len / n, slot_width = draw(rng, 0.3, 0.5) * w;
  std::vector<double> slot_length(n, 0.0), hole_radius(n, 0.0);  // one of the two is set
  for (int k = 0; k < n; ++k) {
    if (rng.uniform() < 0.7f)
      slot_length[k] = std::max(draw(rng, 0.3, 0.75) * cell, 1.2 * slot_width);
    else
      hole_radius[k] = draw(rng, 0.2, 0.3) * w;
  }
  const LoopsAt loops = [=](double spacing) {
    std::vector<Polyline2> l = {
        rounded_polygon_loop(rectangle({0, 0}, len / 2, w / 2, 0), {end, end, end, end}, spacing)};
    for (int k = 0; k < n; ++k) {
      const Vec2 c(-len / 2 + cell * (k + 0.5), 0);
      const double cap = slot_width / 2;
      l.push_back(slot_length[k] > 0 ? reversed(rounded_polygon_loop(rectangle(c, slot_length[k] / 2, cap, 0),
                                                                     {cap, cap, cap, cap}, spacing))
                                     : round_hole(c, hole_radius[k], spacing));
    }
    return l;
  };
  extrude_loops(loops, thickness, vertices, V, F);
}

void hex_nut_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  const double flats = draw(rng, 1.0, 1.6), thickness = draw(rng, 0.35, 0.9) * flats;
  const double bore = draw(rng, 0.25, 0.36) * flats,
               corner = fillet_or_sharp(rng, flats / std::sqrt(3.0), 0.15);
  const LoopsAt loops = [=](double spacing) {
    Polyline2 hexagon;
    for (int k = 0; k < 6; ++k)
      hexagon.emplace_back(flats / std::sqrt(3.0) * std::cos(M_PI / 6 + k * M_PI / 3),
                           flats / std::sqrt(3.0) * std::sin(M_PI / 6 + k * M_PI / 3));
    return std::vector<Polyline2>{rounded_polygon_loop(hexagon, std::vector<double>(6, corner), spacing),
                                  round_hole({0, 0}, bore, spacing)};
  };
  extrude_loops(loops, thickness, vertices, V, F);
}

void spur_gear_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  // Pitch radius 1, module 2 / teeth: tips at 1 + module, roots at 1 - 1.25 module (the usual
  // proportions), trapezoidal teeth with rounded corners.
  const int teeth = pick(rng, 10, 28);
  const double module = 2.0 / teeth, tip = 1 + module, root = 1 - 1.25 * module;
  const double tip_half = draw(rng, 0.25, 0.35) * M_PI / teeth,
               root_half = draw(rng, 0.5, 0.6) * M_PI / teeth;
  const double thickness = draw(rng, 0.15, 0.5), bore = draw(rng, 0.15, 0.35);
  // Lightening holes in the web between the bore and the roots, when there is room.
  const int windows = rng.below(2) && 0.85 * root - bore > 0.3 ? pick(rng, 4, 6) : 0;
  const double ring = (bore + 0.85 * root) / 2;
  const double window = std::min(0.35 * (0.85 * root - bore), 0.6 * M_PI * ring / std::max(windows, 1));
  const LoopsAt loops = [=](double spacing) {
    Polyline2 corners;
    std::vector<double> radii;
    for (int k = 0; k < teeth; ++k) {
      const double mid = 2 * M_PI * k / teeth;
      for (const auto& [r, angle, rounding] :
           {std::tuple{root, mid - root_half, 0.25}, std::tuple{tip, mid - tip_half, 0.15},
            std::tuple{tip, mid + tip_half, 0.15}, std::tuple{root, mid + root_half, 0.25}}) {
        corners.emplace_back(r * std::cos(angle), r * std::sin(angle));
        radii.push_back(rounding * module);
      }
    }
    std::vector<Polyline2> l = {rounded_polygon_loop(corners, radii, spacing),
                                round_hole({0, 0}, bore, spacing)};
    for (int k = 0; k < windows; ++k) {
      const double angle = 2 * M_PI * (k + 0.5) / windows;
      l.push_back(round_hole({ring * std::cos(angle), ring * std::sin(angle)}, window, spacing));
    }
    return l;
  };
  extrude_loops(loops, thickness, vertices, V, F);
}

}  // namespace qloss
