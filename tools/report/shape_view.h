// shape_view.h: one test shape as the report's 3D viewer shows it (viewer.js decodes it).
//
// {"name", "caption",
//  "input": {"V": positions, "F": triangles, "sharp": positions},   the normalised input mesh (its
//           vertices are the "vertices" layer) and the samples along its sharp edges
//  "recons": [{"label", "P": positions, "patch": labels, "F": triangles,  a model's reconstruction:
//           its points, each point's AtlasNet patch and the patches' uv-grid triangles over P
//           "hit": labels, "recall": number}, ...]}  1 where a sharp sample has a reconstruction
//           point within 1 % of the input's bounding-box diagonal (its edge_recall_1pct), else 0
// (blobs: geometry_blob.h). The sharp edges are qloss eval's (geometry/sharp_edges.h: dihedral
// angle >= sharp_angle_deg, boundary and non-manifold edges, sampled every 0.5 % of the diagonal),
// taken by tools/render/sharp_picture.h's sharp_recall_samples, so "recall" is eval.csv's
// edge_recall_1pct for that shape.
#pragma once
#include <string>
#include <vector>

#include "core/io/json.h"
#include "tools/train/sample.h"
#include "tools/train/trained_model.h"

namespace qloss {

struct LabelledReconstruction {
  std::string label;  // the model's name on the page ("trained here", a table row's label)
  Reconstruction r;
};

Json shape_view(const Sample& s, const std::vector<LabelledReconstruction>& recons, const std::string& caption,
                double sharp_angle_deg = 30.0);

// The counts a browser should draw for a shape_view (the report's test): triangles and points of
// the input layers (mesh, vertices, sharp samples) and of the first reconstruction (points, patches).
struct ViewCounts {
  int64_t mesh_triangles, vertices, sharp_samples, recon_points, patch_triangles;
};
ViewCounts view_counts(const Json& view);

}  // namespace qloss
