// abc_features.h: the sharp curves of an ABC features file (Koch et al., CVPR 2019), read and
// mapped into a prepared sample's frame.
//
// ABC ships, beside each raw mesh `*_trimesh_NNN.obj`, a `*_features_NNN.yml` (NH-Rep ships them
// as `<stem>.yml` beside `<stem>.obj`): YAML whose top-level mapping has a list `curves`; each
// curve is a mapping with, among others, `sharp: true|false` and `vert_indices: [i, j, ...]`,
// 0-based indices into the OBJ's vertices in order along the curve. The files come in both YAML
// styles: block (ABC's: `curves:` then `- key: value` lines, flow lists wrapped over lines) and
// flow (NH-Rep's: `{curves: [{key: value, ...}, ...]}` wrapped over lines).
//
// The reader reads just the YAML those files use: block mappings and sequences by indentation (a
// sequence may sit at its key's indentation), flow `[...]` / `{...}` across lines, plain and
// quoted scalars, `#` comments and `---`. Anything else — block scalars (`|`, `>`), tabs as
// indentation, wrapped plain scalars, unclosed brackets, nesting deeper than 200, a `sharp` that
// is not true / false, an index that is not a non-negative integer — throws qloss::Error naming
// the file and line. Of each curve only `sharp` and `vert_indices` are kept.
//
// Names: R raw vertices (the OBJ's), S segments, A annotated vertices.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/sharp_edges.h"

namespace qloss {

struct FeatureCurve {
  bool sharp = false;             // `sharp: true` (false when absent)
  std::vector<int> vert_indices;  // in order along the curve (none when absent)
  int line = 0;                   // the line where the curve starts, for messages
};

// The curves of a features file's text; `what` (a path) names it in errors.
std::vector<FeatureCurve> parse_abc_features(const std::string& text, const std::string& what);
std::vector<FeatureCurve> read_abc_features(const std::string& path);

// S by 2: every pair of consecutive, distinct vert_indices of a sharp curve, lower index first,
// rows ascending, each pair once (curves that share a pair sample it once). Curves with
// `sharp: false` give none.
MatrixX2i sharp_curve_segments(const std::vector<FeatureCurve>& curves);

// How many rows of `segments` (S by 2, raw indices) are not a side of any face of F (#F by 3).
// An annotation of this very mesh has none; one that numbers another mesh's vertices has many.
Eigen::Index segments_off_mesh(const MatrixX2i& segments, const MatrixX3i& F);

// The annotated sharp curves in a sample's frame.
struct SharpCurves {
  MatrixX3d V;          // A by 3: the segments' vertices, each once, (raw - centre) / scale
  Eigen::VectorXi raw;  // A: each row's index among the raw vertices, ascending
  MatrixX2i E;          // S by 2: the segments, as rows of V (sample them with edge_samples)
};

// Inputs: raw R by 3 (the OBJ's vertices), segments S by 2 (indices < R, checked), centre and
// scale > 0: the sample's metadata unit_sphere_centre / unit_sphere_scale, so that a sample vertex
// is (raw - centre) / scale (geometry/normalize_unit_sphere.h).
SharpCurves sharp_curves_in_frame(const MatrixX3d& raw, const MatrixX2i& segments, const Eigen::RowVector3d& centre,
                                  double scale);

}  // namespace qloss
