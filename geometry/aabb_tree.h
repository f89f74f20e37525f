// aabb_tree.h: closest points on a triangle mesh.
//
// A BoxTree (box_tree.h) over the triangles' bounding boxes, leaves of at most 8 triangles;
// in a leaf, a triangle whose own box is farther than the best distance so far is skipped, and
// the others get the exact test of point_triangle.h. Among faces at exactly the
// same distance the lowest face index wins, so answers do not depend on the tree's shape.
// Batch queries run in parallel, one output row per query, and match single queries bit for
// bit at any thread count.
#pragma once
#include <Eigen/Core>

#include "geometry/box_tree.h"
#include "geometry/mesh.h"

namespace qloss {

struct MeshPoint {
  int face = -1;             // nearest face (the lowest index among equally near ones)
  Eigen::RowVector3d point;  // closest point on that face
  double sq_distance = 0.0;  // squared distance from the query to point
};

class AabbTree {
 public:
  // Inputs: V #V by 3 positions, F #F by 3 triangles (at least one). The tree keeps a copy of
  // the triangles, so V and F may go away.
  AabbTree(const MatrixX3d& V, const MatrixX3i& F);

  // The closest point of the mesh to p.
  MeshPoint closest(const Eigen::RowVector3d& p) const;

  // Inputs: P #P by 3 query points. Outputs: sq_distances #P, faces #P, points #P by 3.
  void closest(const MatrixX3d& P, Eigen::VectorXd& sq_distances, Eigen::VectorXi& faces, MatrixX3d& points) const;

 private:
  MatrixX3d corners_;  // 3 rows (a, b, c) per triangle, in the tree's leaf order
  BoxTree tree_;
  MatrixX3d lo_, hi_;  // #F by 3 bounding box of each triangle, in leaf order
};

}  // namespace qloss
