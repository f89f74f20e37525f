// simplify.h: quadric edge-collapse simplification to an exact vertex count.
//
// Garland & Heckbert, "Surface simplification using quadric error metrics" (SIGGRAPH 1997),
// as in Garland's QSlim: every vertex carries the sum of its faces' plane quadrics, each
// weighted by the face's area, plus heavily weighted planes perpendicular to its boundary
// edges. The cheapest edge collapse goes first. The merged vertex goes to the cheapest allowed
// one of: the minimiser of the summed quadric (the 3x3 solve, only when that system is
// well-conditioned), the two ends and their midpoint. As in MeshLab (VCG), the cost is
// penalised when the collapse leaves badly shaped triangles, so that flat regions (where every
// collapse is free) do not grow fans around one vertex. A collapse is refused when it would
// break the link condition (the mesh stays a 2-manifold of the same topology), turn a face
// normal by more than max_normal_angle, or make a face degenerate. This is the preprocessing of
// Agarwal et al. (BMVC 2019): every ABC component becomes a mesh of exactly 2500 vertices.
#pragma once
#include "geometry/mesh.h"

namespace qloss {

struct SimplifyOptions {
  // Weight of the planes through boundary edges, perpendicular to their face (QSlim's default);
  // multiplied by the squared edge length, as the face planes are by their area.
  double boundary_weight = 1000.0;
  // A collapse may turn no surviving face normal by more than this (degrees, in (0, 180]).
  double max_normal_angle = 90.0;
  // The minimiser of the quadric is a candidate when the 3x3 block of the summed quadric has
  // λ_min / λ_max above this. On the ABC meshes 1e-3 gave up to 1.8 times and 1e-2 up to 3
  // times larger Hausdorff errors, and 0 (any invertible system) up to 1.7 times.
  double min_rcond = 1e-6;
  // Collapses that leave a face of quality 4√3·area / Σ edge² below this have their cost
  // multiplied by quality_threshold / quality (MeshLab's QualityThr); 0 turns the penalty off.
  double quality_threshold = 0.3;
};

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles, possibly with boundary, meant for one connected component; the two
//      ends of an edge in 3 or more faces (non-manifold) are kept where they are, with all
//      their edges
//   target_vertices  the exact number of vertices of the output; at most the number of
//      vertices that F references (else throws: refine first, see resample_to_count.h)
//   options  see SimplifyOptions
// Outputs:
//   Vout  target_vertices by 3: the surviving vertices in their input order, each at its last
//         placement (a vertex that absorbed none keeps its input position exactly)
//   Fout  #Fout by 3, the surviving faces in input order, oriented as in F
// If the checks leave no allowed collapse before the target, the normal check is relaxed in
// steps; when only the link condition is left and it blocks every collapse (a torus cannot go
// below 7 vertices, a tetrahedron below 4), throws.
void simplify(const MatrixX3d& V, const MatrixX3i& F, int target_vertices, MatrixX3d& Vout,
              MatrixX3i& Fout, const SimplifyOptions& options = {});

}  // namespace qloss
