// point_metrics.h: scores between two point sets: F-score and normal consistency.
//
// P is the prediction and Q the reference; both are matched by nearest neighbour (KdTree,
// kd_tree.h), in both directions.
//   - F-score at threshold τ (Tatarchenko et al., "What do single-view 3D reconstruction
//     networks learn?", CVPR 2019): precision = fraction of P closer than τ (strictly) to some
//     point of Q; recall = fraction of Q closer than τ to some point of P;
//     F = 2 precision recall / (precision + recall), and 0 when both are 0.
//   - Normal consistency (Mescheder et al., "Occupancy networks", CVPR 2019): for each point
//     the |cos| between its normal and that of its nearest neighbour in the other set,
//     averaged over P→Q and over Q→P, then the two means averaged. Normals need not be unit
//     (their cosine is taken); a zero normal counts as 0. Unoriented: n and -n agree.
#pragma once
#include "geometry/mesh.h"

namespace qloss {

struct FScore {
  double precision = 0.0;
  double recall = 0.0;
  double f = 0.0;
};

// Inputs: P #P by 3 prediction, Q #Q by 3 reference (both non-empty), threshold τ > 0.
FScore f_score(const MatrixX3d& P, const MatrixX3d& Q, double threshold);

// Inputs: P #P by 3 with normals NP #P by 3, Q #Q by 3 with normals NQ #Q by 3. Returns a
// value in [0, 1].
double normal_consistency(const MatrixX3d& P, const MatrixX3d& NP, const MatrixX3d& Q, const MatrixX3d& NQ);

}  // namespace qloss
