// simplify.h: quadric edge-collapse simplification to an exact vertex count.
//
// Garland & Heckbert, "Surface simplification using quadric error metrics" (SIGGRAPH 1997),
// as in Garland's QSlim: every vertex carries the sum of the (area-weighted) quadrics of its
// face planes plus heavily weighted planes perpendicular to its boundary edges; the edge whose
// contraction costs least is collapsed first, into the point that minimises the summed quadric
// (the 3x3 solve when it is well-conditioned, else the best of the two ends and the midpoint).
// A collapse is refused when it would break the link condition (the mesh stays a 2-manifold of
// the same topology), flip a face normal by more than max_normal_angle, or create a
// degenerate triangle. This is the preprocessing of Agarwal et al. (BMVC 2019): every ABC
// component becomes a mesh of exactly 2500 vertices.
#pragma once
#include "geometry/mesh.h"

namespace qloss {

struct SimplifyOptions {
  // Weight of the planes through boundary edges, perpendicular to their face (QSlim's default);
  // multiplied by the squared edge length, like the face planes are by their area.
  double boundary_weight = 1000.0;
  // A collapse may turn no surviving face normal by more than this (degrees, in (0, 180]).
  double max_normal_angle = 90.0;
  // The optimal point is used when the 3x3 block of the quadric has
  // λ_min / λ_max above this (otherwise the best of the ends and the midpoint).
  double min_rcond = 1e-3;
  // Collapses that leave a face of quality (4√3·area / Σ edge²) below this are penalised in
  // proportion (MeshLab's QualityThr); 0 turns the penalty off.
  double quality_threshold = 0.3;
};

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles: edge-manifold (each edge in at most 2 faces), possibly with boundary;
//      meant for one connected component
//   target_vertices  the exact number of vertices of the output; at most the number of
//      vertices that F references (else throws: refine first, see resample_to_count.h)
//   options  see SimplifyOptions
// Outputs:
//   Vout  target_vertices by 3, the surviving vertices in their input order (a survivor keeps
//         its index order but moves to its optimal position)
//   Fout  #Fout by 3, the surviving faces in input order, oriented as in F
// Throws when the link condition blocks every collapse before the target (e.g. a torus cannot
// go below 7 vertices); the normal check is relaxed before that (see simplify.cpp).
void simplify(const MatrixX3d& V, const MatrixX3i& F, int target_vertices, MatrixX3d& Vout,
              MatrixX3i& Fout, const SimplifyOptions& options = {});

}  // namespace qloss
