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

// #F * 3 by 3: the corners of each face, in face order (after checking the indices).
MatrixX3d face_corners(const MatrixX3d& V, const MatrixX3i& F) {
  QLOSS_CHECK(F.rows() > 0, "AabbTree: expected at least one face");
  check_faces(F, V.rows(), "AabbTree");
  MatrixX3d C(3 * F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) C.row(3 * f + k) = V.row(F(f, k));
  return C;
}

// #F by 3 lower and upper corners of the boxes of the triangles whose corners are C.
void triangle_boxes(const MatrixX3d& C, MatrixX3d& lo, MatrixX3d& hi) {
  lo.resize(C.rows() / 3, 3);
  hi.resize(C.rows() / 3, 3);
  for (Eigen::Index f = 0; f < lo.rows(); ++f) {
    lo.row(f) = C.row(3 * f).cwiseMin(C.row(3 * f + 1)).cwiseMin(C.row(3 * f + 2));
    hi.row(f) = C.row(3 * f).cwiseMax(C.row(3 * f + 1)).cwiseMax(C.row(3 * f + 2));
  }
}

BoxTree triangle_tree(const MatrixX3d& C) {
  MatrixX3d lo, hi;
  triangle_boxes(C, lo, hi);
  return BoxTree(lo, hi, kLeafSize);
}

}  // namespace

AabbTree::AabbTree(const MatrixX3d& V, const MatrixX3i& F) : corners_(face_corners(V, F)), tree_(triangle_tree(corners_)) {
  const MatrixX3d by_face = corners_;
  const auto& order = tree_.order();
  for (size_t i = 0; i < order.size(); ++i) corners_.middleRows(3 * Eigen::Index(i), 3) = by_face.middleRows(3 * order[i], 3);
  triangle_boxes(corners_, lo_, hi_);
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
