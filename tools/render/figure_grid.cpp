// figure_grid.cpp: the rows-by-columns figure with per-column framing (figure_grid.h).
#include "tools/render/figure_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "tools/render/font.h"

namespace qloss {

namespace {

constexpr int kCaption = 28;                             // the strip under each drawing
constexpr int kDrawHeight = kFigureCellHeight - kCaption;
constexpr int kScale = 2;                                // text scale
constexpr double kMargin = 0.03, kMaxZoom = 4.0;

// The zoom and centre that show every vertex and point of column c (figure_grid.h).
void frame_column(const FigureGrid& g, size_t c, Canvas& canvas) {
  const size_t C = g.column_labels.size();
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  for (size_t r = 0; r < g.row_labels.size(); ++r)
    for (const GridRow& layer : g.cells[r * C + c].layers) {
      const double pad = layer.F.rows() > 0 ? 0.0 : point_radius(layer);
      for (Eigen::Index i = 0; i < layer.V.rows(); ++i) {
        const double x = layer.V.row(i).dot(g.view.right), y = layer.V.row(i).dot(g.view.up);
        lo_x = std::min(lo_x, x - pad), hi_x = std::max(hi_x, x + pad);
        lo_y = std::min(lo_y, y - pad), hi_y = std::max(hi_y, y + pad);
      }
    }
  canvas.zoom = 1.0;
  canvas.centre = {0.0, 0.0};
  if (!(lo_x <= hi_x)) return;  // nothing drawn in this column
  const double unit = canvas.scale();  // pixels per unit length at zoom 1
  const double half_w = 0.5 * (1.0 - 2 * kMargin) * canvas.image.width, half_h = 0.5 * (1.0 - 2 * kMargin) * canvas.image.height;
  const double ext_x = 0.5 * (hi_x - lo_x), ext_y = 0.5 * (hi_y - lo_y);
  double zoom = kMaxZoom;
  if (ext_x > 0) zoom = std::min(zoom, half_w / (unit * ext_x));
  if (ext_y > 0) zoom = std::min(zoom, half_h / (unit * ext_y));
  canvas.zoom = zoom;
  canvas.centre = {0.5 * (lo_x + hi_x), 0.5 * (lo_y + hi_y)};
}

}  // namespace

Image render_figure_grid(const FigureGrid& g) {
  const size_t R = g.row_labels.size(), C = g.column_labels.size();
  QLOSS_CHECK(R >= 1 && C >= 1, "render_figure_grid: expected at least one row and one column, got ", R, " rows and ",
              C, " columns");
  QLOSS_CHECK(g.cells.size() == R * C, "render_figure_grid: expected ", R * C, " cells (", R, " rows by ", C,
              " columns), got ", g.cells.size());
  const int W = kFigureLabelWidth + kFigureCellWidth * int(C), H = kFigureHeader + kFigureCellHeight * int(R);
  Image out(W, H);
  for (size_t c = 0; c < C; ++c) {
    Canvas canvas(kFigureCellWidth * kSupersample, kDrawHeight * kSupersample);
    frame_column(g, c, canvas);
    const double zoom = canvas.zoom;
    const Eigen::Vector2d centre = canvas.centre;
    for (size_t r = 0; r < R; ++r) {
      Canvas cell(kFigureCellWidth * kSupersample, kDrawHeight * kSupersample);
      cell.zoom = zoom;
      cell.centre = centre;
      for (const GridRow& layer : g.cells[r * C + c].layers) draw_grid_row(layer, g.view, cell);
      blit(out, downsample(cell.image, kSupersample), kFigureLabelWidth + kFigureCellWidth * int(c),
           kFigureHeader + kFigureCellHeight * int(r));
    }
  }
  // Text and rules, over the drawings. The column labels, wrapped, at scale 2 when all fit the
  // header so, else at 1 (as many lines as fit).
  const int line = text_height(kScale) + 4;
  auto lines_fitting = [](int scale) { return (kFigureHeader - 4) / (text_height(scale) + scale * 2); };
  int header_scale = kScale;
  for (const std::string& label : g.column_labels)
    if (int(wrap(label, kFigureCellWidth - 12, kScale).size()) > lines_fitting(kScale)) header_scale = 1;
  const int header_line = text_height(header_scale) + header_scale * 2;
  for (size_t c = 0; c < C; ++c) {
    const int x = kFigureLabelWidth + kFigureCellWidth * int(c);
    std::vector<std::string> lines = wrap(g.column_labels[c], kFigureCellWidth - 12, header_scale);
    lines.resize(std::min<size_t>(lines.size(), size_t(lines_fitting(header_scale))));
    const int top = (kFigureHeader - header_line * int(lines.size())) / 2 + header_scale;
    for (size_t i = 0; i < lines.size(); ++i)
      draw_text(out, x + (kFigureCellWidth - text_width(lines[i], header_scale)) / 2, top + header_line * int(i), lines[i],
                kText, header_scale);
    fill_rect(out, x, 0, 1, H, kRule);
  }
  for (size_t i = 0; i < g.legend.size() && 4 + line * int(i) + text_height(kScale) <= kFigureHeader; ++i)
    draw_text(out, 10, 4 + line * int(i), elide(g.legend[i].first, kFigureLabelWidth - 20, kScale), g.legend[i].second,
              kScale);
  for (size_t r = 0; r < R; ++r) {
    const int y = kFigureHeader + kFigureCellHeight * int(r);
    fill_rect(out, 0, y, W, 1, kRule);
    const std::vector<std::string> lines = wrap(g.row_labels[r], kFigureLabelWidth - 20, kScale);
    const int top = y + (kFigureCellHeight - line * int(lines.size())) / 2;
    for (size_t i = 0; i < lines.size(); ++i) draw_text(out, 10, top + line * int(i), lines[i], kText, kScale);
    for (size_t c = 0; c < C; ++c) {
      const std::string caption = elide(g.cells[r * C + c].caption, kFigureCellWidth - 12, kScale);
      const int x = kFigureLabelWidth + kFigureCellWidth * int(c);
      draw_text(out, x + (kFigureCellWidth - text_width(caption, kScale)) / 2,
                y + kDrawHeight + (kCaption - text_height(kScale)) / 2, caption, kText, kScale);
    }
  }
  return out;
}

}  // namespace qloss
