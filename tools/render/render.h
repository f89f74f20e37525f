// render.h: a small software rasteriser for meshes and point clouds, with a z-buffer.
//
// Orthographic cameras look at the origin and frame the unit sphere (shapes are normalised into it,
// geometry/normalize_unit_sphere.h), so the same shape fills the same part of every picture.
// Shading is Lambert plus ambient with a light fixed to the camera (upper left, in front): faces are
// flat shaded with their own normal, turned towards the viewer (two-sided, since CAD meshes are
// not always consistently oriented), and points are drawn as small shaded spheres ("impostors":
// a disc whose depth and normal bulge like a sphere's), so they occlude each other correctly.
// Everything is drawn serially in input order and ties in depth keep the first drawn: the same
// input gives the same bytes.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross
#include <span>
#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "tools/render/image.h"

namespace qloss {

// An orthographic camera: an orthonormal frame in world coordinates, `toward` pointing from the
// scene to the camera (the camera looks along -toward). Screen x follows `right`, screen y `up`.
struct View {
  std::string name;
  Eigen::RowVector3d right, up, toward;
};

// The camera on the unit sphere at azimuth (degrees, about +y, from +z towards +x) and elevation
// (degrees, towards +y), upright: screen x stays horizontal (in the x-z plane). At elevation 90
// it looks straight down with -z at the top of the screen.
View view_from_angles(std::string name, double azimuth_deg, double elevation_deg);

// The three fixed views of every comparison, y up: "front 3/4" (azimuth 35, elevation 25: the +x,
// +y and +z sides), "back 3/4" (azimuth 215, elevation -25: the other three, so every side of a
// box is seen once) and "side" (from +x, edge-on to the x = const planes: shows how flat the
// planar faces of a reconstruction are).
std::vector<View> standard_views();

// A picture with its depth buffer, so several meshes and point sets can share one scene.
// By default it frames the unit sphere; zoom and centre frame something else (figure_grid.h):
// the point centre (world units along the view's right and up) lands at the picture's centre and
// lengths are zoom times larger.
struct Canvas {
  Image image;
  std::vector<float> depth;  // height * width; distance along -toward, +inf where nothing is drawn
  double zoom = 1.0;                       // > 0
  Eigen::Vector2d centre = {0.0, 0.0};     // (right, up) coordinates drawn at the picture's centre

  Canvas(int width, int height, Rgb background = kWhite);
  // Pixels per unit length: zoom times the scale at which the unit sphere's diameter is 94% of
  // the shorter side.
  double scale() const;
};

// Draws the triangles F of vertices V, flat shaded.
// Inputs:
//   V             #V by 3 positions (the unit sphere is framed; anything outside is clipped)
//   F             #F by 3 triangles, indices into V
//   colour        the base colour of every face
//   face_colours  empty, or #F base colours (one per face; e.g. AtlasNet patches)
void render_mesh(const MatrixX3d& V, const MatrixX3i& F, const View& view, Canvas& canvas, Rgb colour,
                 std::span<const Rgb> face_colours = {});

// Draws each point as a shaded sphere of radius radius_px pixels on the screen.
// Inputs:
//   P              #P by 3 positions
//   colour         the base colour of every point
//   radius_px      > 0
//   point_colours  empty, or #P base colours
void render_points(const MatrixX3d& P, const View& view, Canvas& canvas, Rgb colour, double radius_px,
                   std::span<const Rgb> point_colours = {});

}  // namespace qloss
