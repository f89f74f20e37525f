// sharp_edges.h: the sharp edges and corners of a triangle mesh, and points sampled along them.
//
// An edge is a pair of vertices joined by a side of some face; its faces are the faces with
// that side. With options o:
//   - two faces (an interior manifold edge): sharp when its dihedral angle — the angle between
//     the two unit face normals, 0 for a flat pair, 90° on a cube — is at least o.angle_deg.
//     When the two faces run through the edge in the same direction (inconsistently oriented),
//     one normal is flipped first, so a flat pair still reads 0 whatever the orientation.
//   - one face (a boundary edge): sharp when o.boundary (default): an open border is a feature
//     the reconstruction should reach, like a crease.
//   - three or more faces (non-manifold): sharp when o.non_manifold (default): such an edge
//     joins sheets, which CAD meshes only do along features.
// Zero-area faces (a zero cross product, as face_normals) have no normal: they are left out
// as if absent, so they neither make an edge sharp through a meaningless angle nor hide a
// crease of their neighbours (clean_mesh drops them the same way). An edge whose only faces
// are zero-area is not an edge at all.
// A corner is a vertex where three or more sharp edges meet (the 8 corners of a cube).
//
// Sampling (deterministic, no RNG): an edge of length L gets n = max(1, ceil(L / spacing))
// points at the midpoints of its n equal segments, a + (k + 1/2) (b - a) / n, k = 0 .. n-1,
// edges in the order of SharpEdges::E; the corners are kept apart, at their vertex positions.
#pragma once
#include <Eigen/Core>

#include "geometry/mesh.h"

namespace qloss {

using MatrixX2i = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>;

struct SharpEdgeOptions {
  double angle_deg = 30.0;  // an interior edge is sharp at a dihedral angle >= this, in (0, 180]
  bool boundary = true;     // edges with one face count as sharp
  bool non_manifold = true; // edges with three or more faces count as sharp
};

struct SharpEdges {
  MatrixX2i E;                // #S by 2 sharp edges, lower vertex first, rows in ascending order
  Eigen::VectorXi faces;      // #S: how many (non-zero-area) faces the edge has: 1, 2 or more
  Eigen::VectorXd angle_deg;  // #S: the dihedral angle in degrees of two-face edges, NaN otherwise
  Eigen::VectorXi corners;    // #C vertices where >= 3 sharp edges meet, ascending
};

// Inputs: V #V by 3, F #F by 3. The options are checked (angle_deg in (0, 180]).
SharpEdges sharp_edges(const MatrixX3d& V, const MatrixX3i& F, const SharpEdgeOptions& options = {});

struct SharpSamples {
  MatrixX3d points;      // #P by 3 points along the sharp edges
  Eigen::VectorXi edge;  // #P: the row of SharpEdges::E each point lies on
  MatrixX3d corners;     // #C by 3 corner positions, in the order of SharpEdges::corners
};

// Inputs: V #V by 3 (the mesh of `sharp`), spacing > 0 (a length; qloss eval uses 0.005 times
// the bounding-box diagonal).
SharpSamples sharp_edge_samples(const MatrixX3d& V, const SharpEdges& sharp, double spacing);

// The same points along any edges E (#E by 2 rows of V), without corners: what
// sharp_edge_samples does for SharpEdges::E, for edges found another way (abc_features.h).
SharpSamples edge_samples(const MatrixX3d& V, const MatrixX2i& E, double spacing);

// The length of V's axis-aligned bounding-box diagonal (0 for no vertices).
double bounding_box_diagonal(const MatrixX3d& V);

}  // namespace qloss
