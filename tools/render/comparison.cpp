// comparison.cpp: the grid of views and shapes (comparison.h).
#include "tools/render/comparison.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "geometry/connected_components.h"
#include "tools/render/font.h"

namespace qloss {

namespace {

constexpr int kTileWidth = 300, kTileHeight = 220;  // one view of one shape, title strip included
constexpr int kTileTitle = 16;                       // the strip above each drawing
constexpr int kHeader = 30;                          // the overall title (when there is one)

Image render_tile(const GridRow& row, const View& view) {
  Canvas canvas(kTileWidth * kSupersample, (kTileHeight - kTileTitle) * kSupersample);
  draw_grid_row(row, view, canvas);
  return downsample(canvas.image, kSupersample);
}

}  // namespace

// The default: about the spacing of #P points spread over a shape's surface (~sqrt(area / P) with
// area ~ 4 for a shape in the unit sphere), shrunk a little so neighbours stay apart, within limits
// that keep a few points visible and many points distinct.
double point_radius(const GridRow& row) {
  if (row.point_radius > 0) return row.point_radius;
  return std::clamp(0.8 / std::sqrt(double(std::max<Eigen::Index>(row.V.rows(), 1))), 0.008, 0.03);
}

void draw_grid_row(const GridRow& row, const View& view, Canvas& canvas) {
  if (row.F.rows() > 0)
    render_mesh(row.V, row.F, view, canvas, row.colour, row.colours);
  else
    render_points(row.V, view, canvas, row.colour, point_radius(row) * canvas.scale(), row.colours);
}

Image render_grid(const std::vector<GridRow>& rows, const std::vector<View>& views, const std::string& title) {
  QLOSS_CHECK(!rows.empty() && !views.empty(), "render_grid: expected at least one row and one view, got ",
              rows.size(), " rows and ", views.size(), " views");
  const int top = title.empty() ? 0 : kHeader;
  const int W = kTileWidth * int(views.size()), H = top + kTileHeight * int(rows.size());
  Image out(W, H);
  const std::string heading = elide(title, W - 20, 2);
  draw_text(out, (W - text_width(heading, 2)) / 2, (kHeader - text_height(2)) / 2 + 2, heading, kText, 2);
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t v = 0; v < views.size(); ++v) {
      const int x = kTileWidth * int(v), y = top + kTileHeight * int(r);
      blit(out, render_tile(rows[r], views[v]), x, y + kTileTitle);
      const std::string label = elide(rows[r].label + " - " + views[v].name, kTileWidth - 8);
      draw_text(out, x + (kTileWidth - text_width(label)) / 2, y + (kTileTitle - text_height()) / 2 + 1, label, kText);
      if (v > 0) fill_rect(out, x, y, 1, kTileHeight, kRule);
    }
  for (size_t r = 0; r < rows.size(); ++r) fill_rect(out, 0, top + kTileHeight * int(r), W, 1, kRule);
  return out;
}

Image render_comparison(const Comparison& c) {
  QLOSS_CHECK(c.F.rows() > 0, "render_comparison: the input mesh has no faces");
  std::vector<GridRow> rows;
  auto count = [](Eigen::Index n, const char* what) { return std::to_string(n) + " " + what; };
  rows.push_back({"input mesh (" + count(c.F.rows(), "faces") + ")", c.V, c.F, {176, 196, 222}, {}});
  rows.push_back({"input vertices (" + count(c.V.rows(), "points") + ")", c.V, {}, {70, 110, 170}, {}});
  if (c.recon.rows() > 0) {
    GridRow row{"reconstruction (" + count(c.recon.rows(), "points") + ")", c.recon, {}, {230, 120, 30}, {}};
    QLOSS_CHECK(c.recon_patch.size() == 0 || c.recon_patch.size() == c.recon.rows(), "render_comparison: expected ",
                c.recon.rows(), " patch indices (one per reconstructed point) or none, got ", c.recon_patch.size());
    for (Eigen::Index i = 0; i < c.recon_patch.size(); ++i) row.colours.push_back(patch_colour(c.recon_patch[i]));
    rows.push_back(std::move(row));
  }
  if (c.patch_F.rows() > 0) {
    Eigen::VectorXi component;
    const int patches = connected_components(c.patch_F, component);
    GridRow row{"patch meshes (" + count(patches, "patches") + ")", c.patch_V, c.patch_F, {}, {}};
    for (Eigen::Index f = 0; f < component.size(); ++f) row.colours.push_back(patch_colour(component[f]));
    rows.push_back(std::move(row));
  }
  return render_grid(rows, standard_views(), c.title);
}

}  // namespace qloss
