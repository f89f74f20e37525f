// box_tree.h: a bounding-box hierarchy, the search structure behind AabbTree and KdTree.
//
// Items (triangles, points) are given by their axis-aligned boxes. Each node is split at the
// median of its items' box centres along the longest axis of those centres, down to leaves of
// at most leaf_size items; median splits keep the depth at about log2(#items). A search visits
// the nodes nearer child first and skips every node whose box is farther than the best
// distance found so far plus a margin η for rounding: the distances a caller computes for its
// items are only accurate to a few ε times the coordinates, so without the margin an item whose
// computed distance ties with (or undercuts by an ulp) the best one could be skipped. With it,
// a caller that breaks ties by lowest item index gets exactly the answer of a loop over all
// items, whatever the tree's shape. η = 1e-13 (max |coordinate| of the boxes + max |q|).
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <utility>
#include <vector>

#include "geometry/mesh.h"

namespace qloss {

class BoxTree {
 public:
  // Inputs: lo, hi #N by 3 item boxes (N >= 1); leaf_size >= 1.
  BoxTree(const MatrixX3d& lo, const MatrixX3d& hi, int leaf_size);

  // Item index at each leaf position: leaves hold consecutive positions.
  const std::vector<int>& order() const { return order_; }

  // Calls visit(position, limit) for the items of every leaf that may hold something as near
  // to p as `best` (a squared distance that visit lowers as it finds nearer items), nearest
  // leaves first. limit is the squared distance beyond which an item's box cannot hold a
  // better item, for callers that test item boxes themselves.
  template <class Visit>
  void search(const Eigen::RowVector3d& p, const double& best, Visit&& visit) const {
    const Eigen::Array3d q = p.transpose().array();
    const double eta = kMargin * (extent_ + q.abs().maxCoeff());
    const auto limit = [&] {
      const double radius = std::sqrt(best) + eta;
      return radius * radius;
    };
    struct Entry {
      int node;
      double sq_distance;  // from q to the node's box
    };
    Entry stack[2 * kMaxDepth];
    int top = 0;
    stack[top++] = {0, box_sq_distance(q, nodes_[0].lo, nodes_[0].hi)};
    while (top > 0) {
      const Entry e = stack[--top];
      if (e.sq_distance > limit()) continue;  // best may have shrunk since the push
      const Node& node = nodes_[e.node];
      if (node.right < 0) {
        for (int i = node.begin; i < node.end; ++i) visit(i, limit());
        continue;
      }
      Entry near{e.node + 1, box_sq_distance(q, nodes_[e.node + 1].lo, nodes_[e.node + 1].hi)};
      Entry far{node.right, box_sq_distance(q, nodes_[node.right].lo, nodes_[node.right].hi)};
      if (far.sq_distance < near.sq_distance) std::swap(near, far);
      const double bound = limit();
      if (far.sq_distance <= bound) stack[top++] = far;  // the nearer child is popped first
      if (near.sq_distance <= bound) stack[top++] = near;
    }
  }

  // Squared distance from q to the box [lo, hi] (0 inside).
  template <class A, class B>
  static double box_sq_distance(const Eigen::Array3d& q, const A& lo, const B& hi) {
    return (lo - q).max(q - hi).max(0.0).square().sum();
  }

 private:
  static constexpr int kMaxDepth = 64;      // the stack holds at most 2 entries per level
  static constexpr double kMargin = 1e-13;  // η per unit of coordinate magnitude

  struct Node {
    Eigen::Array3d lo, hi;   // box of the node's items
    int begin = 0, end = 0;  // its items: leaf positions [begin, end)
    int right = -1;          // second child (the first is the next node); -1 for a leaf
  };

  int build(int begin, int end, const MatrixX3d& lo, const MatrixX3d& hi, int leaf_size, int depth);

  std::vector<Node> nodes_;
  std::vector<int> order_;
  double extent_ = 0.0;  // max |coordinate| of all boxes
};

}  // namespace qloss
