// aabb_tree.cpp: nearest face through a box tree (see aabb_tree.h).
#include "geometry/aabb_tree.h"

#include <limits>

#include "core/error.h"
#include "core/parallel.h"
#include "geometry/check_mesh.h"
#include "geometry/point_triangle.h"

namespace qloss {
namespace {

constexpr int kLeafSize = 8;

// #F by 3 lower and upper corners of the boxes of the triangles, in face order (after checking
// the indices).
BoxTree triangle_tree(const MatrixX3d& V, const MatrixX3i& F) {
  QLOSS_CHECK(F.rows() > 0, "AabbTree: expected at least one face");
  check_faces(F, V.rows(), "AabbTree");
  MatrixX3d lo(F.rows(), 3), hi(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    lo.row(f) = V.row(F(f, 0)).cwiseMin(V.row(F(f, 1))).cwiseMin(V.row(F(f, 2)));
    hi.row(f) = V.row(F(f, 0)).cwiseMax(V.row(F(f, 1))).cwiseMax(V.row(F(f, 2)));
  }
  return BoxTree(lo, hi, kLeafSize);
}

}  // namespace

// The boxes by face live only while the tree is built; the corners and boxes the searches read
// are then laid out in leaf order straight from V and F (no copy in face order: 120 bytes per
// face less at the peak of a big mesh's Hausdorff error).
AabbTree::AabbTree(const MatrixX3d& V, const MatrixX3i& F) : tree_(triangle_tree(V, F)) {
  const auto& order = tree_.order();
  corners_.resize(3 * Eigen::Index(order.size()), 3);
  lo_.resize(Eigen::Index(order.size()), 3);
  hi_.resize(Eigen::Index(order.size()), 3);
  for (size_t i = 0; i < order.size(); ++i) {
    const Eigen::Index row = Eigen::Index(i);
    for (int k = 0; k < 3; ++k) corners_.row(3 * row + k) = V.row(F(order[i], k));
    lo_.row(row) = corners_.row(3 * row).cwiseMin(corners_.row(3 * row + 1)).cwiseMin(corners_.row(3 * row + 2));
    hi_.row(row) = corners_.row(3 * row).cwiseMax(corners_.row(3 * row + 1)).cwiseMax(corners_.row(3 * row + 2));
  }
}

MeshPoint AabbTree::closest(const Eigen::RowVector3d& p) const {
  MeshPoint best;
  best.sq_distance = std::numeric_limits<double>::infinity();
  const auto& order = tree_.order();
  const Eigen::Array3d q = p.transpose().array();
  tree_.search(p, best.sq_distance, [&](int i, double limit) {
    if (BoxTree::box_sq_distance(q, lo_.row(i).transpose().array(), hi_.row(i).transpose().array()) > limit) return;
    const TrianglePoint t = point_triangle_closest(p, corners_.row(3 * i), corners_.row(3 * i + 1), corners_.row(3 * i + 2));
    if (t.sq_distance < best.sq_distance || (t.sq_distance == best.sq_distance && order[i] < best.face))
      best = {order[i], t.point, t.sq_distance};
  });
  return best;
}

void AabbTree::closest(const MatrixX3d& P, Eigen::VectorXd& sq_distances, Eigen::VectorXi& faces,
                       MatrixX3d& points) const {
  sq_distances.resize(P.rows());
  faces.resize(P.rows());
  points.resize(P.rows(), 3);
  parallel_for(P.rows(), 256, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const MeshPoint m = closest(P.row(i));
      sq_distances(i) = m.sq_distance;
      faces(i) = m.face;
      points.row(i) = m.point;
    }
  });
}

}  // namespace qloss
