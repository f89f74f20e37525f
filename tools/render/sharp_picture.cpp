// sharp_picture.cpp: sharp-edge samples coloured by recall beside the reconstruction (sharp_picture.h).
#include "tools/render/sharp_picture.h"

#include <cstdio>

#include "core/error.h"
#include "geometry/sharp_edges.h"
#include "geometry/sharp_metrics.h"
#include "tools/render/render.h"

namespace qloss {

GridRow sharp_recall_samples(const SharpPicture& p, Eigen::Index* recalled_out, Eigen::Index* samples_out) {
  QLOSS_CHECK(p.F.rows() > 0, "render_sharp_recall: the input mesh has no faces");
  QLOSS_CHECK(p.recon.rows() > 0, "render_sharp_recall: no reconstructed points");
  const double diagonal = bounding_box_diagonal(p.V);
  const SharpEdges sharp = sharp_edges(p.V, p.F, {.angle_deg = p.angle_deg});
  const SharpSamples s = sharp_edge_samples(p.V, sharp, p.spacing * diagonal);
  const Eigen::VectorXd d = nearest_distances(p.recon, s.points);
  GridRow samples{"", s.points, {}, kMissed, {}, 0.012};
  Eigen::Index recalled = 0;
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    const bool near = d(i) < 0.01 * diagonal;
    recalled += near;
    samples.colours.push_back(near ? kRecalled : kMissed);
  }
  char label[160];
  std::snprintf(label, sizeof label, "edge samples, %lld/%lld within 1%%", (long long)recalled, (long long)s.points.rows());
  samples.label = label;
  if (recalled_out) *recalled_out = recalled;
  if (samples_out) *samples_out = s.points.rows();
  return samples;
}

Image render_sharp_recall(const SharpPicture& p) {
  QLOSS_CHECK(p.recon_patch.size() == 0 || p.recon_patch.size() == p.recon.rows(), "render_sharp_recall: expected ",
              p.recon.rows(), " patch indices (one per reconstructed point) or none, got ", p.recon_patch.size());
  GridRow samples = sharp_recall_samples(p);
  GridRow recon{"reconstruction (" + std::to_string(p.recon.rows()) + " points)", p.recon, {}, {230, 120, 30}, {}};
  for (Eigen::Index i = 0; i < p.recon_patch.size(); ++i) recon.colours.push_back(patch_colour(p.recon_patch[i]));
  std::vector<GridRow> rows;
  rows.push_back({"input mesh (" + std::to_string(p.F.rows()) + " faces)", p.V, p.F, {176, 196, 222}, {}});
  rows.push_back(std::move(samples));
  rows.push_back(std::move(recon));
  return render_grid(rows, standard_views(), p.title);
}

}  // namespace qloss
