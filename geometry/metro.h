// metro.h: distances between two surfaces by sampling, as the Metro tool does
// (Cignoni, Rocchini, Scopigno, "Metro: measuring error on simplified surfaces", 1998).
//
// Conventions:
//   - The one-sided distance A→B is measured from points on A to their closest points on the
//     surface B (point_triangle.h, AabbTree), never to B's samples.
//   - Points on A are `samples` area-weighted uniform samples (sample_surface.h) AND every
//     vertex of A used by a face. The max is taken over both (a sampled max can only miss the
//     true one, and corners are where the farthest points usually are); mean and RMS are over
//     the uniform samples only, so they estimate the area-weighted mean (1/|A|)∫_A d(x, B) dx
//     and its root-mean-square without the bias of the vertex distribution.
//   - The symmetric Hausdorff distance is max(max A→B, max B→A).
//   - The generator is used for A's samples, then B's, so a seed gives the same numbers.
#pragma once
#include <Eigen/Core>

#include "core/rng.h"
#include "geometry/mesh.h"

namespace qloss {

struct DistanceStats {
  double max = 0.0;   // largest distance
  double mean = 0.0;  // mean distance
  double rms = 0.0;   // root of the mean squared distance
};

struct Metro {
  DistanceStats a_to_b;  // from points of A to the surface B
  DistanceStats b_to_a;  // from points of B to the surface A
  double hausdorff = 0.0;
};

// Max, mean and RMS of the square roots of sq_distances (#N >= 1), summed in index order.
DistanceStats distance_stats(const Eigen::VectorXd& sq_distances);

// Distances from each point of a cloud to a mesh (no vertices added: P is all there is).
// Inputs: P #P by 3 points, V #V by 3 and F #F by 3 the mesh.
DistanceStats point_cloud_to_mesh(const MatrixX3d& P, const MatrixX3d& V, const MatrixX3i& F);

// Inputs: VA, FA and VB, FB the two meshes; samples per mesh (>= 1); rng.
Metro metro(const MatrixX3d& VA, const MatrixX3i& FA, const MatrixX3d& VB, const MatrixX3i& FB, Eigen::Index samples,
            Rng& rng);

}  // namespace qloss
