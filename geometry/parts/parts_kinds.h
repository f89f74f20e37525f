// parts_kinds.h: one generator per part kind, behind make_part (parts.h).
//
// Each draws its dimensions from `rng` first (which draws it makes depends only on earlier
// draws, so a seed fixes the part), then builds the solid with about `vertices` vertices. Sizes are in
// arbitrary units, about 1 to 4 across; the dataset pipeline normalises them anyway.
#pragma once
#include "core/rng.h"
#include "geometry/mesh.h"

namespace qloss {

// A uniform double in [lo, hi) and a uniform integer in [lo, hi].
inline double draw(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform_double(); }
inline int pick(Rng& rng, int lo, int hi) { return lo + int(rng.below(uint32_t(hi - lo + 1))); }

// A fillet radius of 0.1 to `most` times `edge`, or a sharp corner (0), each half of the time:
// never a fillet so small that it only makes slivers.
inline double fillet_or_sharp(Rng& rng, double edge, double most) {
  return rng.below(2) ? draw(rng, 0.1, most) * edge : 0.0;
}

// Extrusions (parts_extruded.cpp).
void plate_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void l_bracket_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void t_bracket_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void slotted_bar_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void hex_nut_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void spur_gear_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);

// Solids of revolution and the rounded box (parts_revolved.cpp).
void flange_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void washer_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void stepped_shaft_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void bushing_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void pulley_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
void filleted_box_part(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);

}  // namespace qloss
