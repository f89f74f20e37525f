// kd_tree.h: nearest neighbours in a point set.
//
// A BoxTree (box_tree.h) over the points themselves (boxes of zero size), leaves of at most 8
// points, so with its median splits it is a k-d tree. Among points at exactly the same
// distance the lowest index wins, so answers do not depend on the tree's shape. Batch queries
// run in parallel, one output row per query.
#pragma once
#include <Eigen/Core>

#include "geometry/box_tree.h"
#include "geometry/mesh.h"

namespace qloss {

class KdTree {
 public:
  // Inputs: P #P by 3 points (at least one). The tree keeps a copy.
  explicit KdTree(const MatrixX3d& P);

  // Index of the point nearest to q; sq_distance receives its squared distance.
  int nearest(const Eigen::RowVector3d& q, double& sq_distance) const;

  // Inputs: Q #Q by 3 queries. Outputs: I #Q nearest point indices, sq_distances #Q.
  void nearest(const MatrixX3d& Q, Eigen::VectorXi& I, Eigen::VectorXd& sq_distances) const;

 private:
  BoxTree tree_;
  MatrixX3d points_;  // the points, in the tree's leaf order
};

}  // namespace qloss
