// comparison.h: one picture comparing an input mesh with its reconstruction, from several views.
//
// A grid: one column per view (render.h's standard_views: front 3/4, back 3/4, side) and one row
// per shape, each tile titled "<row label> - <view>", under an overall title, on white. Tiles are rendered
// at twice the size and downsampled (anti-aliasing); text is drawn after, pixel-sharp. Every shape
// must already be in the unit-sphere frame (geometry/normalize_unit_sphere.h); nothing is
// rescaled, so all rows are drawn at the same scale and positions compare directly.
#pragma once
#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "tools/render/image.h"
#include "tools/render/render.h"

namespace qloss {

// One row of the grid: a mesh when F has rows, else the points V.
struct GridRow {
  std::string label;
  MatrixX3d V;               // #V by 3
  MatrixX3i F;               // #F by 3, or 0 rows for a point set
  Rgb colour;                // base colour
  std::vector<Rgb> colours;  // empty, or one base colour per face (mesh) or per point
  double point_radius = 0;   // points: the radius in world units, 0 for one that suits their count
};

// The radius, in world units, row's points are drawn with: row.point_radius, or when that is 0
// about the spacing of row.V.rows() points over a shape in the unit sphere.
double point_radius(const GridRow& row);

// Draws row's mesh (shaded, in row.colours or row.colour) or points (spheres of point_radius(row))
// into canvas; row.label is not drawn.
void draw_grid_row(const GridRow& row, const View& view, Canvas& canvas);

// Inputs: rows (at least one), views (at least one), title (drawn on top; may be empty).
// Returns a picture 300 * #views pixels wide with 220-pixel rows.
Image render_grid(const std::vector<GridRow>& rows, const std::vector<View>& views, const std::string& title);

// What render_comparison shows; every field but V and F may stay empty (the {} initialisers let
// designated initialisers leave fields out without warnings). Build it in place:
//   render_comparison({.V = V, .F = F, .recon = r.points, .recon_patch = r.patch, .title = "part 7"})
struct Comparison {
  MatrixX3d V{};            // #V by 3 input mesh, drawn shaded and then as its vertices
  MatrixX3i F{};            // #F by 3
  MatrixX3d recon{};        // #P by 3 reconstructed points (0 rows: no such row)
  Eigen::VectorXi recon_patch{};  // empty, or #P: the AtlasNet patch of each point (as
                                  // Reconstruction::patch), drawn in that patch's patch_colour
  MatrixX3d patch_V{};      // AtlasNet patch meshes (0 faces: no such row), connected component
  MatrixX3i patch_F{};      // k in patch_colour(k) (components in order of their first face, so
                            // patches written in order match the points' colours)
  std::string title{};
};

// Rows: "input mesh", "input vertices", then "reconstruction" and "patch meshes" when given.
Image render_comparison(const Comparison& c);

}  // namespace qloss
