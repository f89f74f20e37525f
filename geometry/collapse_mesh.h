// collapse_mesh.h: the mutable triangle mesh that simplify() collapses edges of.
//
// A vertex-face incidence structure (as in QSlim and VCG) rather than a half-edge one: every
// vertex keeps the list of its live faces, a face keeps its three corners. Collapsing the edge
// (u, v) kills the faces that hold both, renames v to u in the others (so each surviving face
// keeps its orientation) and moves u. The checks that decide whether a collapse is allowed live
// here too: the link condition of Dey et al. ("Topology preserving edge contraction", 1999),
// which keeps a 2-manifold (with boundary) a 2-manifold, and the geometric check that no
// surviving face flips or degenerates.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/mesh.h"

namespace qloss {

struct CollapseMesh {
  MatrixX3d V;                        // #V by 3 current positions
  MatrixX3i F;                        // #F by 3 current corners (v renamed to u on a collapse)
  std::vector<std::vector<int>> VF;   // #V lists of live incident faces, in increasing order
  std::vector<uint8_t> face_alive;    // #F
  std::vector<uint8_t> vertex_alive;  // #V: referenced by a live face
  std::vector<uint8_t> boundary;      // #V: on a boundary edge (an edge of one face)
  std::vector<uint8_t> frozen;        // #V: on a non-manifold edge (3 or more faces): kept as is
  std::vector<uint32_t> stamp;        // #V: bumped whenever a vertex moves or absorbs another
  int live_vertices = 0;
};

// Inputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles, no face repeating a vertex (throws); the ends of an edge in 3 or more
//      faces are frozen
// Outputs:
//   M  the collapse mesh; unreferenced vertices of V are not alive
void collapse_mesh(const MatrixX3d& V, const MatrixX3i& F, CollapseMesh& M);

// The live vertices that share a face with u, sorted, without duplicates.
std::vector<int> vertex_neighbors(const CollapseMesh& M, int u);

// Whether collapsing the edge (u, v) keeps the mesh a 2-manifold with the same topology:
// the common neighbours of u and v are exactly the opposite corners of the edge's faces, no
// face (u, a, b) has a twin (v, a, b), and an interior edge does not join two boundary vertices.
// False when u or v is frozen (the condition is for 2-manifolds).
bool link_condition(const CollapseMesh& M, int u, int v);

// The shape quality 4√3·area / Σ edge² of triangle (a, b, c): 1 when equilateral, 0 when
// degenerate. Outputs its unnormalised normal n = (b - a) × (c - a).
double triangle_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c, Eigen::Vector3d& n);

// The smallest triangle_quality of the surviving faces around u and v once both move to p, or
// -1 when the move would turn a face normal by more than acos(min_cos) or make a face
// degenerate (a face that was degenerate already may stay so, and is not counted).
double collapse_quality(const CollapseMesh& M, int u, int v, const Eigen::Vector3d& p,
                        double min_cos);

// Collapses the edge (u, v) into u placed at p: v dies, the faces of the edge die, u's stamp
// is bumped. The caller has checked link_condition and collapse_quality.
void collapse_edge(int u, int v, const Eigen::Vector3d& p, CollapseMesh& M);

// Outputs the live mesh, compacted: live vertices in increasing original index, live faces in
// increasing original index, renumbered.
//   Vout  #live_vertices by 3
//   Fout  #live_faces by 3
void live_mesh(const CollapseMesh& M, MatrixX3d& Vout, MatrixX3i& Fout);

}  // namespace qloss
