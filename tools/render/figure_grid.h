// figure_grid.h: a figure of R rows by C columns of drawings from one view (qloss experiment's
// table1.png and table1_sharp.png: a row per network, a column per test shape).
//
// Layout, in pixels: a label column kFigureLabelWidth wide at the left (each row's label, wrapped at
// spaces), a header kFigureHeader high on top (each column's label; the legend in the corner above
// the row labels), then kFigureCellWidth by kFigureCellHeight cells, each a drawing with its caption
// under it. So a figure is kFigureLabelWidth + C * kFigureCellWidth wide (4 columns: 2330) and
// kFigureHeader + R * kFigureCellHeight high, whatever it shows.
//
// Each column is framed alone (Canvas::zoom, Canvas::centre): one scale and centre for all its
// cells, the largest at which every vertex and point of every cell of the column is inside the
// drawing with a 3% margin (at most 4 times the unit-sphere framing), so a column's cells compare
// directly and nothing is clipped. Drawings are rendered at twice the size and downsampled, then
// text is drawn pixel-sharp; everything runs serially in order, so the same figure gives the same
// bytes.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "tools/render/comparison.h"
#include "tools/render/image.h"
#include "tools/render/render.h"

namespace qloss {

inline constexpr int kFigureLabelWidth = 250, kFigureHeader = 48;
inline constexpr int kFigureCellWidth = 520, kFigureCellHeight = 420;

struct FigureCell {
  std::vector<GridRow> layers;  // drawn into one picture in this order (their labels are not drawn); may be empty
  std::string caption;          // under the drawing; may be empty
};

struct FigureGrid {
  std::vector<std::string> row_labels;     // R >= 1
  std::vector<std::string> column_labels;  // C >= 1
  std::vector<FigureCell> cells;           // R * C, row by row: cells[r * C + c]
  View view;
  std::vector<std::pair<std::string, Rgb>> legend;  // lines in the top-left corner, each in its colour; may be empty
};

Image render_figure_grid(const FigureGrid& g);

}  // namespace qloss
