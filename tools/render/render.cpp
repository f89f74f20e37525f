// render.cpp: cameras, the z-buffered triangle and sphere rasterisers, shading (render.h).
//
// Screen coordinates are continuous with pixel (x, y) covering [x, x+1) x [y, y+1); a pixel is
// drawn when its centre (x + 0.5, y + 0.5) is covered (the usual sampling rule, as in OpenGL).
#include "tools/render/render.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace qloss {

static constexpr double kPi = 3.14159265358979323846;

View view_from_angles(std::string name, double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * kPi / 180.0, el = elevation_deg * kPi / 180.0;
  View v;
  v.name = std::move(name);
  v.toward = {std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
  v.right = {std::cos(az), 0.0, -std::sin(az)};  // y_world x toward, normalised, at any elevation
  v.up = v.toward.cross(v.right);
  return v;
}

std::vector<View> standard_views() {
  return {view_from_angles("front 3/4", 35.0, 25.0), view_from_angles("back 3/4", 215.0, -25.0),
          view_from_angles("side", 90.0, 0.0)};
}

Canvas::Canvas(int width, int height, Rgb background)
    : image(width, height, background),
      depth(size_t(width) * size_t(height), std::numeric_limits<float>::infinity()) {}

double Canvas::scale() const { return zoom * 0.47 * std::min(image.width, image.height); }

namespace {

// A world point on the screen: (x, y) in pixels, depth along -toward in world units.
struct ScreenPoint {
  double x, y, depth;
};

ScreenPoint project(const Eigen::RowVector3d& p, const View& view, const Canvas& canvas) {
  const double s = canvas.scale();
  return {0.5 * canvas.image.width + s * (p.dot(view.right) - canvas.centre.x()),
          0.5 * canvas.image.height - s * (p.dot(view.up) - canvas.centre.y()), -p.dot(view.toward)};
}

// Lambert + ambient for a normal given in camera coordinates (right, up, toward), unit length.
Rgb shade(Rgb base, double nx, double ny, double nz) {
  constexpr double kAmbient = 0.3, kDiffuse = 0.7;
  static const Eigen::Vector3d kLight = Eigen::Vector3d(-0.35, 0.55, 0.76).normalized();
  const double k = kAmbient + kDiffuse * std::max(0.0, nx * kLight.x() + ny * kLight.y() + nz * kLight.z());
  auto channel = [k](uint8_t c) { return uint8_t(std::min(255L, std::lround(c * k))); };
  return {channel(base.r), channel(base.g), channel(base.b)};
}

// The depth test: draws colour at (x, y) when depth is nearer than what is there.
void plot(Canvas& canvas, int x, int y, double depth, Rgb colour) {
  float& d = canvas.depth[size_t(y) * size_t(canvas.image.width) + size_t(x)];
  if (float(depth) >= d) return;
  d = float(depth);
  set_pixel(canvas.image, x, y, colour);
}

// Pixel range [lo, hi] whose centres may lie in [a, b], clipped to [0, n) (empty when lo > hi).
// Clamped in double first, so far-away coordinates cannot overflow an int.
void pixel_range(double a, double b, int n, int& lo, int& hi) {
  lo = int(std::clamp(std::floor(a - 0.5), 0.0, double(n)));
  hi = int(std::clamp(std::ceil(b - 0.5), -1.0, double(n - 1)));
}

// Columns [lo, hi] within [x0, x1] whose pixel centres on the line y = yc may lie in triangle p:
// the x extent of the triangle within yc +- 1e-6, widened by a pixel, so that it holds every pixel
// the edge test accepts (whose rounding is far smaller) and a sliver costs its length, not its box.
void chord_range(const ScreenPoint (&p)[3], double yc, int x0, int x1, int& lo, int& hi) {
  constexpr double kBand = 1e-6;
  double l = std::numeric_limits<double>::infinity(), r = -l;
  for (int i = 0; i < 3; ++i) {
    const ScreenPoint &a = p[i], &b = p[(i + 1) % 3];
    if (std::abs(a.y - yc) <= kBand) l = std::min(l, a.x), r = std::max(r, a.x);
    for (const double h : {yc - kBand, yc + kBand})
      if ((a.y < h) != (b.y < h)) {
        const double x = a.x + (h - a.y) / (b.y - a.y) * (b.x - a.x);
        l = std::min(l, x), r = std::max(r, x);
      }
  }
  if (!(l <= r)) {
    lo = 1, hi = 0;
    return;
  }
  pixel_range(l - 1.0, r + 1.0, x1 + 1, lo, hi);
  lo = std::max(lo, x0);
}

}  // namespace

void render_mesh(const MatrixX3d& V, const MatrixX3i& F, const View& view, Canvas& canvas, Rgb colour,
                 std::span<const Rgb> face_colours) {
  QLOSS_CHECK(face_colours.empty() || face_colours.size() == size_t(F.rows()), "render_mesh: expected ", F.rows(),
              " face colours (one per face) or none, got ", face_colours.size());
  QLOSS_CHECK(V.allFinite(), "render_mesh: a vertex position is not finite");
  QLOSS_CHECK(F.size() == 0 || (F.minCoeff() >= 0 && F.maxCoeff() < V.rows()),
              "render_mesh: a face index is outside 0 .. ", V.rows() - 1);
  const int W = canvas.image.width, H = canvas.image.height;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    Eigen::RowVector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    if (!(len > 0.0)) continue;  // degenerate: no area, no normal
    n /= len;
    if (n.dot(view.toward) < 0.0) n = -n;  // two-sided: the side facing the camera
    const Rgb lit = shade(face_colours.empty() ? colour : face_colours[size_t(f)], n.dot(view.right), n.dot(view.up),
                          n.dot(view.toward));

    const ScreenPoint p[3] = {project(a, view, canvas), project(b, view, canvas), project(c, view, canvas)};
    // Edge functions: e_i(x, y) is twice the signed area of (p[i+1], p[i+2], (x, y)); all three
    // have the sign of the whole triangle's area inside it, and e_i / area is the barycentric
    // weight of p[i].
    const double area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
    if (area == 0.0) continue;  // seen edge-on
    auto edge = [&](int i, double x, double y) {
      const ScreenPoint &u = p[(i + 1) % 3], &w = p[(i + 2) % 3];
      return ((w.x - u.x) * (y - u.y) - (w.y - u.y) * (x - u.x)) / area;
    };
    int x0, x1, y0, y1;
    pixel_range(std::min({p[0].x, p[1].x, p[2].x}), std::max({p[0].x, p[1].x, p[2].x}), W, x0, x1);
    pixel_range(std::min({p[0].y, p[1].y, p[2].y}), std::max({p[0].y, p[1].y, p[2].y}), H, y0, y1);
    for (int y = y0; y <= y1; ++y) {
      int xa, xb;
      chord_range(p, y + 0.5, x0, x1, xa, xb);
      for (int x = xa; x <= xb; ++x) {
        const double l0 = edge(0, x + 0.5, y + 0.5), l1 = edge(1, x + 0.5, y + 0.5), l2 = edge(2, x + 0.5, y + 0.5);
        if (l0 < 0.0 || l1 < 0.0 || l2 < 0.0) continue;
        plot(canvas, x, y, l0 * p[0].depth + l1 * p[1].depth + l2 * p[2].depth, lit);
      }
    }
  }
}

void render_points(const MatrixX3d& P, const View& view, Canvas& canvas, Rgb colour, double radius_px,
                   std::span<const Rgb> point_colours) {
  QLOSS_CHECK(point_colours.empty() || point_colours.size() == size_t(P.rows()), "render_points: expected ",
              P.rows(), " point colours (one per point) or none, got ", point_colours.size());
  QLOSS_CHECK(P.allFinite(), "render_points: a point position is not finite");
  QLOSS_CHECK(radius_px > 0.0, "render_points: expected a positive radius in pixels, got ", radius_px);
  const int W = canvas.image.width, H = canvas.image.height;
  const double radius_world = radius_px / canvas.scale();
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const ScreenPoint c = project(P.row(i), view, canvas);
    const Rgb base = point_colours.empty() ? colour : point_colours[size_t(i)];
    int x0, x1, y0, y1;
    pixel_range(c.x - radius_px, c.x + radius_px, W, x0, x1);
    pixel_range(c.y - radius_px, c.y + radius_px, H, y0, y1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        // (dx, dy) on the unit disc; the sphere's normal there is (dx, -dy, nz) in camera
        // coordinates (screen y points down) and its front surface is nz * radius nearer.
        const double dx = (x + 0.5 - c.x) / radius_px, dy = (y + 0.5 - c.y) / radius_px;
        const double d2 = dx * dx + dy * dy;
        if (d2 > 1.0) continue;
        const double nz = std::sqrt(1.0 - d2);
        plot(canvas, x, y, c.depth - radius_world * nz, shade(base, dx, -dy, nz));
      }
  }
}

}  // namespace qloss
