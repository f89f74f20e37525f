// kd_tree.cpp: nearest point through a box tree of points (see kd_tree.h).
#include "geometry/kd_tree.h"

#include <limits>

#include "core/parallel.h"

namespace qloss {

KdTree::KdTree(const MatrixX3d& P) : tree_(P, P, 8), points_(P.rows(), 3) {
  const auto& order = tree_.order();
  for (size_t i = 0; i < order.size(); ++i) points_.row(Eigen::Index(i)) = P.row(order[i]);
}

int KdTree::nearest(const Eigen::RowVector3d& q, double& sq_distance) const {
  int best = -1;
  sq_distance = std::numeric_limits<double>::infinity();
  const auto& order = tree_.order();
  tree_.search(q, sq_distance, [&](int i, double) {
    const double d = (points_.row(i) - q).squaredNorm();
    if (d < sq_distance || (d == sq_distance && order[i] < best)) {
      sq_distance = d;
      best = order[i];
    }
  });
  return best;
}

void KdTree::nearest(const MatrixX3d& Q, Eigen::VectorXi& I, Eigen::VectorXd& sq_distances) const {
  I.resize(Q.rows());
  sq_distances.resize(Q.rows());
  parallel_for(Q.rows(), 256, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) I(i) = nearest(Q.row(i), sq_distances(i));
  });
}

}  // namespace qloss
