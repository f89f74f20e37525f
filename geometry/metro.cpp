// metro.cpp: one-sided and symmetric surface distances (see metro.h).
#include "geometry/metro.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "geometry/aabb_tree.h"
#include "geometry/sample_surface.h"

namespace qloss {
namespace {

// #U by 3: the vertices of V that some face of F uses, in index order.
MatrixX3d used_vertices(const MatrixX3d& V, const MatrixX3i& F) {
  std::vector<char> used(static_cast<size_t>(V.rows()), 0);
  for (Eigen::Index i = 0; i < F.size(); ++i) used[size_t(F.data()[i])] = 1;
  MatrixX3d U(std::count(used.begin(), used.end(), 1), 3);
  Eigen::Index row = 0;
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if (used[size_t(v)]) U.row(row++) = V.row(v);
  return U;
}

Eigen::VectorXd sq_distances_to(const AabbTree& tree, const MatrixX3d& P) {
  Eigen::VectorXd sq;
  Eigen::VectorXi faces;
  MatrixX3d points;
  tree.closest(P, sq, faces, points);
  return sq;
}

// From points of surface (V, F) to the surface behind `tree`.
DistanceStats one_sided(const MatrixX3d& V, const MatrixX3i& F, const AabbTree& tree, Eigen::Index samples, Rng& rng) {
  MatrixX3d P;
  Eigen::VectorXi faces;
  sample_surface(V, F, samples, rng, P, faces);
  DistanceStats stats = distance_stats(sq_distances_to(tree, P));
  stats.max = std::max(stats.max, std::sqrt(sq_distances_to(tree, used_vertices(V, F)).maxCoeff()));
  return stats;
}

}  // namespace

DistanceStats distance_stats(const Eigen::VectorXd& sq_distances) {
  QLOSS_CHECK(sq_distances.size() > 0, "distance_stats: expected at least one distance");
  DistanceStats s;
  double sum = 0.0, sum_sq = 0.0;
  for (Eigen::Index i = 0; i < sq_distances.size(); ++i) {
    const double d = std::sqrt(sq_distances(i));
    s.max = std::max(s.max, d);
    sum += d;
    sum_sq += sq_distances(i);
  }
  const double n = double(sq_distances.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sum_sq / n);
  return s;
}

DistanceStats point_cloud_to_mesh(const MatrixX3d& P, const MatrixX3d& V, const MatrixX3i& F) {
  return distance_stats(sq_distances_to(AabbTree(V, F), P));
}

Metro metro(const MatrixX3d& VA, const MatrixX3i& FA, const MatrixX3d& VB, const MatrixX3i& FB, Eigen::Index samples,
            Rng& rng) {
  QLOSS_CHECK(samples >= 1, "metro: expected at least one sample per mesh, got ", samples);
  const AabbTree A(VA, FA), B(VB, FB);
  Metro m;
  m.a_to_b = one_sided(VA, FA, B, samples, rng);
  m.b_to_a = one_sided(VB, FB, A, samples, rng);
  m.hausdorff = std::max(m.a_to_b.max, m.b_to_a.max);
  return m;
}

}  // namespace qloss
