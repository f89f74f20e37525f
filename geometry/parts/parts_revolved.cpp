// parts_revolved.cpp: the turned kinds (flanges, washers, stepped shafts, bushings, pulleys),
// each a counter-clockwise (r, z) profile with filleted corners revolved about the z axis
// (revolve_profile), and the filleted box (rounded_box).
//
// Fillet radii are drawn as fractions of the shorter edge at their corner (at most 0.45 of it,
// or less where the corner turns by more than 90 degrees), so neighbouring arcs never overlap.
// Bores and the outer corners of shoulders stay sharp, as turned parts usually have them: every
// part keeps at least one sharp crease around the axis.
#include <algorithm>
#include <cmath>

#include "geometry/parts/parts_kinds.h"
#include "geometry/parts/parts_profile.h"
#include "geometry/parts/parts_solids.h"

namespace qloss {

namespace {

// A revolve_profile profile: the (r, z) corners rounded by their radii.
ProfileAt rounded_profile(const Polyline2& corners, const std::vector<double>& radii) {
  return [=](double spacing) { return rounded_polygon_loop(corners, radii, spacing); };
}

}  // namespace

void flange_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  // A disc of radius R and thickness t with a hub of radius rh up to height H, bored through.
  const double bore = draw(rng, 0.15, 0.35), hub = bore + draw(rng, 0.15, 0.3),
               R = hub + draw(rng, 0.35, 0.8);
  const double t = draw(rng, 0.1, 0.25), H = t + draw(rng, 0.2, 0.7);
  const double edge = fillet_or_sharp(rng, t, 0.45), root = draw(rng, 0.2, 0.45) * std::min(R - hub, H - t);
  const double top = fillet_or_sharp(rng, std::min(hub - bore, H - t), 0.45);
  revolve_profile(rounded_profile({{bore, 0}, {R, 0}, {R, t}, {hub, t}, {hub, H}, {bore, H}},
                                  {0, edge, edge, root, top, 0}),
                  true, vertices, V, F);
}

void washer_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  // Outer radius 1; a third of the washers are conical (Belleville), the inner edge raised.
  const double inner = draw(rng, 0.3, 0.65), t = draw(rng, 0.05, 0.2);
  const double cone = rng.below(3) == 0 ? draw(rng, 0.05, 0.25) : 0.0;
  const double rounding = fillet_or_sharp(rng, t, 0.25);
  revolve_profile(
      rounded_profile({{inner, cone}, {1, 0}, {1, t}, {inner, cone + t}}, {0, rounding, rounding, 0}), true,
      vertices, V, F);
}

void stepped_shaft_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  // 2 to 4 cylinders stacked along z, each radius 0.06 to 0.2 away from the last.
  const int steps = pick(rng, 2, 4);
  std::vector<double> r = {draw(rng, 0.15, 0.45)}, z = {0.0};
  for (int i = 0; i < steps; ++i) {
    z.push_back(z.back() + draw(rng, 0.3, 1.2));
    if (i + 1 == steps) break;
    const double step = draw(rng, 0.06, 0.2), up = r.back() + step, down = r.back() - step;
    r.push_back(rng.below(2) ? (up <= 0.55 ? up : down) : (down >= 0.12 ? down : up));
  }
  // Corners: up from the axis, then each cylinder's wall, then back to the axis.
  Polyline2 corners = {{0, 0}};
  std::vector<double> radii = {0};
  auto length = [&](int i) { return z[i + 1] - z[i]; };
  corners.emplace_back(r[0], 0);
  radii.push_back(fillet_or_sharp(rng, std::min(r[0], length(0)), 0.3));
  // At each shoulder the outer (convex) corner stays sharp, the inner one may have a fillet.
  for (int i = 0; i + 1 < steps; ++i) {
    const double fillet =
        fillet_or_sharp(rng, std::min({std::abs(r[i + 1] - r[i]), length(i), length(i + 1)}), 0.45);
    const bool down = r[i + 1] < r[i];
    corners.emplace_back(r[i], z[i + 1]);
    corners.emplace_back(r[i + 1], z[i + 1]);
    radii.push_back(down ? 0 : fillet);
    radii.push_back(down ? fillet : 0);
  }
  corners.emplace_back(r[steps - 1], z[steps]);
  radii.push_back(fillet_or_sharp(rng, std::min(r[steps - 1], length(steps - 1)), 0.3));
  corners.emplace_back(0, z[steps]);
  radii.push_back(0);
  revolve_profile(rounded_profile(corners, radii), false, vertices, V, F);
}

void bushing_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  // A sleeve (bore rb, outside ro, length L), three times in four with a collar at z = 0.
  const double bore = draw(rng, 0.2, 0.5), outside = bore + draw(rng, 0.08, 0.25), L = draw(rng, 0.6, 2.0);
  const double wall = outside - bore;
  if (rng.below(4) == 0) {
    const double rim = fillet_or_sharp(rng, wall, 0.4);
    revolve_profile(rounded_profile({{bore, 0}, {outside, 0}, {outside, L}, {bore, L}}, {0, rim, rim, 0}),
                    true, vertices, V, F);
    return;
  }
  const double collar = outside + draw(rng, 0.1, 0.35), tc = draw(rng, 0.08, 0.25) * std::min(L, 1.0);
  const double edge = fillet_or_sharp(rng, std::min(tc, collar - outside), 0.4);
  const double root = draw(rng, 0.1, 0.45) * std::min(collar - outside, L - tc);
  const double top = fillet_or_sharp(rng, std::min(wall, L - tc), 0.4);
  revolve_profile(
      rounded_profile({{bore, 0}, {collar, 0}, {collar, tc}, {outside, tc}, {outside, L}, {bore, L}},
                      {0, edge, edge, root, top, 0}),
      true, vertices, V, F);
}

void pulley_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  // Rim radius 1 and width w with a V groove of depth d; half the pulleys have their web
  // recessed on both faces between the hub and the rim.
  // The groove's depth is at most 0.6 of its width, so its flanks lean at most 50 degrees.
  const double bore = draw(rng, 0.12, 0.25), w = draw(rng, 0.3, 0.7), groove = draw(rng, 0.5, 0.8) * w;
  const double d = draw(rng, 0.3, 0.6) * groove, land = (w - groove) / 2;
  const double bottom = draw(rng, 0.05, 0.4) * d, lip = fillet_or_sharp(rng, land, 0.3);
  Polyline2 corners = {{1, 0}, {1, land}, {1 - d, w / 2}, {1, w - land}, {1, w}};
  std::vector<double> radii = {lip, lip, bottom, lip, lip};
  const double hub = bore + draw(rng, 0.1, 0.2), rim = 1 - d - draw(rng, 0.08, 0.15);
  if (rng.below(2) && rim - hub > 0.2) {
    const double recess = draw(rng, 0.2, 0.35) * w,
                 fillet = draw(rng, 0.1, 0.4) * std::min(recess, rim - hub);
    corners.insert(corners.end(), {{rim, w}, {rim, w - recess}, {hub, w - recess}, {hub, w}});
    radii.insert(radii.end(), {0, fillet, fillet, 0});
    corners.insert(corners.end(), {{bore, w}, {bore, 0}, {hub, 0}, {hub, recess}, {rim, recess}, {rim, 0}});
    radii.insert(radii.end(), {0, 0, 0, fillet, fillet, 0});
  } else {
    corners.insert(corners.end(), {{bore, w}, {bore, 0}});
    radii.insert(radii.end(), {0, 0});
  }
  revolve_profile(rounded_profile(corners, radii), true, vertices, V, F);
}

void filleted_box_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F) {
  const Eigen::Vector3d half(draw(rng, 0.4, 1.2), draw(rng, 0.3, 1.0), draw(rng, 0.15, 0.8));
  const double radius = draw(rng, 0.15, 0.5) * half.minCoeff();
  rounded_box(half, radius, pick(rng, 1, 3), vertices, V, F);
}

}  // namespace qloss
