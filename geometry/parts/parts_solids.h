// parts_solids.h: the three ways the part generator turns outlines into closed solids.
//
// Extrusion (plates, brackets, bars, nuts, gears), revolution (flanges, washers, shafts,
// bushings) and the rounded box. Each makes a closed, manifold, outward-oriented mesh with no
// repeated vertices, finely and evenly tessellated: flat faces carry interior vertices, so a
// simplifier has real work to do. The tessellation spacing is chosen so that the mesh has about
// `vertices` vertices (from about -10% to +60%; many small fillet arcs push a part up). Each
// writes V (#V by 3) and F (#F by 3).
#pragma once
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/parts/parts_profile.h"

namespace qloss {

// The loops of an extrusion, or the (r, z) profile of a revolved part, sampled for a given
// spacing (arcs get finer as spacing shrinks; infinity gives the coarsest sampling). The
// builders call it more than once: first coarse to measure the part, last at the spacing chosen.
using LoopsAt = std::function<std::vector<Polyline2>(double spacing)>;
using ProfileAt = std::function<Polyline2(double spacing)>;

// Prism from z = 0 to z = height over the loops (loops[0] the counter-clockwise outline,
// loops[1..] clockwise holes, as triangulate_profile takes them).
void extrude_loops(const LoopsAt& loops, double height, int vertices, MatrixX3d& V, MatrixX3i& F);

// Solid of revolution about the z axis of a profile in the (r, z) half plane that runs
// counter-clockwise (the material on its left):
//   closed = true:  a loop with r > 0 everywhere (a part with a bore);
//   closed = false: from (0, z0) to (0, z1) with z0 < z1 and r > 0 in between; the first and
//                   last segments are radial (z constant) and become flat end discs.
// At least 48 segments around the axis, more when the part is large for the spacing.
void revolve_profile(const ProfileAt& profile, bool closed, int vertices, MatrixX3d& V, MatrixX3i& F);

// Box with half sizes `half` whose edges and corners are rounded with `radius` (the Minkowski
// sum of a smaller box and a ball), 2 fillet_steps segments per quarter turn of fillet.
void rounded_box(const Eigen::Vector3d& half, double radius, int fillet_steps, int vertices, MatrixX3d& V,
                 MatrixX3i& F);

}  // namespace qloss
