// evaluate.h: the paper's metrics (Table 1) and a few more, per shape and over a split.
//
// For input mesh (V, F), normalised into the unit sphere, and its reconstruction (tools/train/trained_model.h):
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
//   edge_recall_1pct, edge_recall_2pct, edge_distance_mean, edge_distance_max,
//   corner_recall_1pct, corner_recall_2pct
//                 how well the reconstruction points reach the input's sharp edges and corners
//                 (geometry/sharp_edges.h: dihedral angle >= options.sharp_angle_deg, boundary and
//                 non-manifold edges; samples every options.sharp_spacing of the diagonal;
//                 geometry/sharp_metrics.h: recall at 1% / 2% of the diagonal, distances in the
//                 unit sphere's units); NaN for a shape without sharp edges / corners
//   sharp_edges, corners  how many the input has
// When the shape has an ABC sharp-curve annotation (tools/prep/sample_annotation.h: its sharp
// curves' segments, in the shape's frame), the same measures against it, its segments sampled as
// the detected edges are (edge_samples, spacing options.sharp_spacing of the diagonal):
//   annotated_recall_1pct, annotated_recall_2pct, annotated_distance_mean
//                 the fraction of annotated samples with a reconstruction point closer than 1% /
//                 2% of the diagonal, and their mean distance to the nearest one
//   annotated_near_detector_1pct  the fraction of annotated samples within 1% of the diagonal of
//                 a detector sample (how much of the annotation the detector finds)
//   detector_near_annotated_1pct  the fraction of detector samples within 1% of an annotated
//                 sample (how much of what the detector finds is annotated)
//   annotated_segments  how many segments the annotation has on this shape
// NaN where a fraction has nothing to count (no annotated or no detector samples); without an
// annotation, eval.csv leaves these cells empty.
// The split's summary: median and max of chamfer_x1e3 and metro_x10 (as the paper), means of all;
// the sharp-feature rows skip NaN and say how many shapes they cover.
#pragma once
#include <string>
#include <vector>

#include "geometry/abc_features.h"
#include "tools/train/trained_model.h"

namespace qloss {

struct ShapeMetrics {
  std::string name;
  double chamfer_x1e3 = 0, metro_x10 = 0, fscore = 0, normal_consistency = 0, quadric = 0;
  double edge_recall_1pct = 0, edge_recall_2pct = 0, edge_distance_mean = 0, edge_distance_max = 0;
  double corner_recall_1pct = 0, corner_recall_2pct = 0;
  int64_t sharp_edges = 0, corners = 0;
  // Against the shape's annotation (filled by evaluate_shape when it is given one).
  bool annotated = false;
  double annotated_recall_1pct = 0, annotated_recall_2pct = 0, annotated_distance_mean = 0;
  double annotated_near_detector_1pct = 0, detector_near_annotated_1pct = 0;
  int64_t annotated_segments = 0;
  std::string annotation_note{};  // set by the caller, for eval.md: why a features file was not used
};

struct EvalOptions {
  uint64_t seed = 0;              // the surface samples' random stream (Metro, F-score)
  double sharp_angle_deg = 30.0;  // dihedral angle from which an edge is sharp, in (0, 180]
  double sharp_spacing = 0.005;   // sharp-edge sample spacing, a fraction of the diagonal
};

// `annotated`: the shape's annotated sharp curves in its frame (geometry/abc_features.h), or null.
ShapeMetrics evaluate_shape(const Sample& s, const Reconstruction& r, const EvalOptions& options,
                            const SharpCurves* annotated = nullptr);
// The default options with this seed.
ShapeMetrics evaluate_shape(const Sample& s, const Reconstruction& r, uint64_t seed);

// eval.csv (one row per shape) and eval.md (the summary table with the conventions, which name
// the options; a section on the annotations when a shape had one, or a features file was not used)
// in out_dir.
void write_evaluation(const std::vector<ShapeMetrics>& rows, const std::string& out_dir, const std::string& title,
                      const EvalOptions& options = {});

// eval.md's summary table ("| metric | median | max | mean |", a row per metric, the sharp-feature
// rows over the shapes that have the feature), for other pages that show it (qloss report).
std::string evaluation_summary(const std::vector<ShapeMetrics>& rows);

// The rows of an eval.csv written by write_evaluation, as written (6 significant digits, nan where
// undefined); `what` names it in errors, which give the line.
std::vector<ShapeMetrics> parse_evaluation(const std::string& csv, const std::string& what);

// The summaries' statistics (eval.md, qloss experiment's tables): the median (mean of the two
// middle values for an even count) and the maximum of the values that are not NaN; NaN when none is.
double median_defined(std::vector<double> v);
double max_defined(const std::vector<double>& v);

}  // namespace qloss
