// evaluate.h: the paper's metrics (Table 1) and a few more, per shape and over a split.
//
// For input mesh (V, F), normalised into the unit sphere, and its reconstruction (tools/trained_model.h):
//   chamfer_x1e3  Chamfer distance × 10³: mean over input vertices of the squared distance to the
//                 nearest output point, plus mean over output points of the squared distance to the
//                 nearest input vertex (AtlasNet's convention, squared distances, 2500 points each)
//   metro_x10     Metro error × 10: the symmetric Hausdorff distance between the input mesh and the
//                 reconstructed AtlasNet patch meshes, by 20000 area-uniform samples per surface
//                 plus all vertices (geometry/metro.h)
//   fscore        F-score at τ = 1% of the input's bounding-box diagonal, reconstruction points
//                 against 2500 area-uniform samples of the input surface (geometry/point_metrics.h)
//   normal_consistency  mean |cos| between patch-mesh vertex normals and input face normals at
//                 nearest points, both directions
//   quadric       the quadric loss Σ_t e_t of this shape (losses/quadric.h), matched as in training
// The split's summary: median and max of chamfer_x1e3 and metro_x10 (as the paper), means of all.
#pragma once
#include <string>
#include <vector>

#include "tools/trained_model.h"

namespace qloss {

struct ShapeMetrics {
  std::string name;
  double chamfer_x1e3 = 0, metro_x10 = 0, fscore = 0, normal_consistency = 0, quadric = 0;
};

ShapeMetrics evaluate_shape(const Sample& s, const Reconstruction& r, uint64_t seed);

// eval.csv (one row per shape) and eval.md (the summary table with the conventions) in out_dir.
void write_evaluation(const std::vector<ShapeMetrics>& rows, const std::string& out_dir, const std::string& title);

}  // namespace qloss
