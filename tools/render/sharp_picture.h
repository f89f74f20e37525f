// sharp_picture.h: which of an input's sharp edges a reconstruction reaches, as a picture.
//
// The grid of comparison.h (columns: render.h's standard views) with three rows: the input mesh
// shaded; the samples along its sharp edges (geometry/sharp_edges.h, as qloss eval takes them),
// green where a reconstruction point is closer than τ = 1% of the input's bounding-box diagonal
// and red where none is (geometry/sharp_metrics.h's edge_recall_1pct is the green fraction);
// and the reconstruction's points. Everything must already be in the unit-sphere frame.
#pragma once
#include <string>

#include "geometry/mesh.h"
#include "tools/render/comparison.h"
#include "tools/render/image.h"

namespace qloss {

inline constexpr Rgb kRecalled{40, 170, 60}, kMissed{220, 40, 40};

// Build it in place: render_sharp_recall({.V = s.V, .F = s.F, .recon = r.points, .title = s.name}).
struct SharpPicture {
  MatrixX3d V{};                  // #V by 3 input mesh
  MatrixX3i F{};                  // #F by 3 (at least one face)
  MatrixX3d recon{};              // #P by 3 reconstructed points (at least one)
  Eigen::VectorXi recon_patch{};  // empty, or #P AtlasNet patches: the points in patch_colour
  double angle_deg = 30.0;        // sharp-edge threshold, as EvalOptions::sharp_angle_deg
  double spacing = 0.005;         // sample spacing, a fraction of the diagonal
  std::string title{};
};

Image render_sharp_recall(const SharpPicture& p);

// The picture's middle row alone: the sharp-edge samples of p.V, p.F as points (radius 0.012),
// kRecalled or kMissed by p.recon, labelled "edge samples, <recalled>/<all> within 1%". Counts
// into *recalled and *samples when given.
GridRow sharp_recall_samples(const SharpPicture& p, Eigen::Index* recalled = nullptr, Eigen::Index* samples = nullptr);

}  // namespace qloss
