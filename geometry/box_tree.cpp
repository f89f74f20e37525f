// box_tree.cpp: median-split construction of the bounding-box hierarchy (see box_tree.h).
#include "geometry/box_tree.h"

#include <algorithm>
#include <limits>
#include <numeric>

#include "core/error.h"

namespace qloss {

BoxTree::BoxTree(const MatrixX3d& lo, const MatrixX3d& hi, int leaf_size) {
  QLOSS_CHECK(lo.rows() > 0 && lo.rows() == hi.rows(), "BoxTree: expected as many lower as upper corners, at least one");
  QLOSS_CHECK(leaf_size >= 1, "BoxTree: expected a leaf size >= 1, got ", leaf_size);
  QLOSS_CHECK(lo.allFinite() && hi.allFinite(), "BoxTree: expected finite boxes");
  extent_ = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  order_.resize(size_t(lo.rows()));
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(size_t(2 * lo.rows() / leaf_size + 2));
  build(0, int(lo.rows()), lo, hi, leaf_size, 0);
}

int BoxTree::build(int begin, int end, const MatrixX3d& lo, const MatrixX3d& hi, int leaf_size, int depth) {
  Node node;
  node.begin = begin;
  node.end = end;
  node.lo = Eigen::Array3d::Constant(std::numeric_limits<double>::infinity());
  node.hi = -node.lo;
  Eigen::Array3d centre_lo = node.lo, centre_hi = node.hi;
  for (int i = begin; i < end; ++i) {
    const Eigen::Array3d l = lo.row(order_[i]).transpose().array(), h = hi.row(order_[i]).transpose().array();
    node.lo = node.lo.min(l);
    node.hi = node.hi.max(h);
    centre_lo = centre_lo.min(0.5 * (l + h));
    centre_hi = centre_hi.max(0.5 * (l + h));
  }
  const int index = int(nodes_.size());
  nodes_.push_back(node);
  if (end - begin <= leaf_size || depth + 1 >= kMaxDepth) return index;
  int axis = 0;
  (centre_hi - centre_lo).maxCoeff(&axis);
  const int middle = begin + (end - begin) / 2;
  // Order by (box centre, item index): a total order, so the split is well defined.
  std::nth_element(order_.begin() + begin, order_.begin() + middle, order_.begin() + end, [&](int a, int b) {
    const double ca = lo(a, axis) + hi(a, axis), cb = lo(b, axis) + hi(b, axis);
    return ca < cb || (ca == cb && a < b);
  });
  build(begin, middle, lo, hi, leaf_size, depth + 1);
  nodes_[index].right = build(middle, end, lo, hi, leaf_size, depth + 1);
  return index;
}

}  // namespace qloss
