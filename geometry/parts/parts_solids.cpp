// parts_solids.cpp: extrusion, revolution and the rounded box.
//
// Watertightness comes from sharing, never from welding: the caps of an extrusion are
// triangulated once in 2D (triangulate_profile keeps the loop points as its first points) and
// the walls are built on exactly those points; a revolved part's rings are shared by the strips
// on both sides and by its end discs; the rounded box numbers each lattice point once.
#include "geometry/parts/parts_solids.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "geometry/parts/triangulate_profile.h"

namespace qloss {

namespace {

constexpr double kCoarse = std::numeric_limits<double>::infinity();

// Vertices per max_edge^2 of area that triangulate_profile leaves in a cap (its interior edges
// end up between max_edge / 2 and max_edge long); measured on the part kinds.
constexpr double kCapDensity = 2.4;

// Vertices and triangles as they are made; `flip` reverses a face (a, b, c) to (a, c, b).
struct Soup {
  std::vector<double> xyz;  // 3 #V
  std::vector<int> tri;     // 3 #F

  int add(double x, double y, double z) {
    xyz.insert(xyz.end(), {x, y, z});
    return int(xyz.size() / 3) - 1;
  }
  void face(int a, int b, int c, bool flip = false) {
    if (flip) std::swap(b, c);
    tri.insert(tri.end(), {a, b, c});
  }
  // The quad a b c d (counter-clockwise seen from outside) as two triangles.
  void quad(int a, int b, int c, int d, bool flip = false) {
    face(a, b, c, flip);
    face(a, c, d, flip);
  }
  void finish(MatrixX3d& V, MatrixX3i& F) const {
    V = Eigen::Map<const MatrixX3d>(xyz.data(), Eigen::Index(xyz.size() / 3), 3);
    F = Eigen::Map<const MatrixX3i>(tri.data(), Eigen::Index(tri.size() / 3), 3);
  }
};

// Adds the triangulated flat face bounded by `ring` (existing vertices whose xy positions form
// a counter-clockwise loop) at height z; interior vertices are new. Faces point up (+z) unless
// `down`.
void add_disc(const std::vector<int>& ring, double z, double spacing, bool down, Soup& soup) {
  Polyline2 loop;
  for (const int v : ring) loop.emplace_back(soup.xyz[3 * v], soup.xyz[3 * v + 1]);
  MatrixX2d P;
  MatrixX3i T;
  triangulate_profile({loop}, spacing, P, T);
  std::vector<int> id(ring);
  for (Eigen::Index i = Eigen::Index(ring.size()); i < P.rows(); ++i)
    id.push_back(soup.add(P(i, 0), P(i, 1), z));
  for (Eigen::Index t = 0; t < T.rows(); ++t) soup.face(id[T(t, 0)], id[T(t, 1)], id[T(t, 2)], down);
}

}  // namespace

void extrude_loops(const LoopsAt& loops_at, double height, int vertices, MatrixX3d& V, MatrixX3i& F) {
  QLOSS_CHECK(height > 0 && vertices > 0,
              "extrude_loops: expected a positive height and vertex count, found ", height, " and ",
              vertices);
  double area = 0, perimeter = 0;
  for (const Polyline2& loop : loops_at(kCoarse)) area += loop_area(loop), perimeter += loop_length(loop);
  const double spacing = std::sqrt((2 * kCapDensity * area + perimeter * height) / vertices);

  std::vector<Polyline2> loops = loops_at(spacing);
  for (Polyline2& loop : loops) loop = resample_polyline(loop, spacing, true);
  MatrixX2d P;
  MatrixX3i T;
  triangulate_profile(loops, spacing, P, T);

  // Vertex rows: bottom cap (P at z = 0), top cap (P at z = height), then the wall's inner
  // layers point by point. Wall vertex (b, l) sits over loop point b at layer l of `layers`.
  const int layers = std::max(1, int(std::lround(height / spacing)));
  Soup soup;
  for (int layer : {0, layers})
    for (Eigen::Index i = 0; i < P.rows(); ++i) soup.add(P(i, 0), P(i, 1), height * layer / layers);
  size_t boundary = 0;
  for (const Polyline2& loop : loops) boundary += loop.size();
  for (size_t b = 0; b < boundary; ++b)
    for (int l = 1; l < layers; ++l) soup.add(P(b, 0), P(b, 1), height * l / layers);
  const int np = int(P.rows());
  auto wall = [&](int b, int l) {
    return l == 0 ? b : l == layers ? np + b : 2 * np + b * (layers - 1) + (l - 1);
  };
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    soup.face(T(t, 0), T(t, 1), T(t, 2), true);
    soup.face(np + T(t, 0), np + T(t, 1), np + T(t, 2));
  }
  // The wall faces the right of each loop's direction: outward for the outline and the holes.
  int first = 0;
  for (const Polyline2& loop : loops) {
    const int n = int(loop.size());
    for (int i = 0; i < n; ++i)
      for (int l = 0; l < layers; ++l) {
        const int b0 = first + i, b1 = first + (i + 1) % n;
        soup.quad(wall(b0, l), wall(b1, l), wall(b1, l + 1), wall(b0, l + 1));
      }
    first += n;
  }
  soup.finish(V, F);
}

void revolve_profile(const ProfileAt& profile_at, bool closed, int vertices, MatrixX3d& V, MatrixX3i& F) {
  QLOSS_CHECK(vertices > 0, "revolve_profile: expected a positive vertex count, found ", vertices);
  // The swept part of the profile: all of it when closed, else without the radial end segments.
  auto swept = [&](const Polyline2& profile) {
    QLOSS_CHECK(profile.size() >= (closed ? 3u : 4u), "revolve_profile: too few profile points (",
                profile.size(), ")");
    QLOSS_CHECK(loop_area(profile) > 0, "revolve_profile: expected a counter-clockwise (r, z) profile");
    if (closed) return profile;
    const Eigen::Vector2d &a = profile[0], &b = profile[1];
    const Eigen::Vector2d &c = profile[profile.size() - 2], &d = profile.back();
    QLOSS_CHECK(a.x() == 0 && d.x() == 0 && a.y() == b.y() && c.y() == d.y() && a.y() < d.y(),
                "revolve_profile: an open profile must start and end on the axis with radial end segments");
    return Polyline2(profile.begin() + 1, profile.end() - 1);
  };
  const Polyline2 coarse = swept(profile_at(kCoarse));
  double r_max = 0, length = closed ? loop_length(coarse) : 0, discs = 0;
  for (size_t i = 0; i < coarse.size(); ++i) {
    QLOSS_CHECK(coarse[i].x() > 0, "revolve_profile: profile point ", i, " is not off the axis");
    r_max = std::max(r_max, coarse[i].x());
    if (!closed && i + 1 < coarse.size()) length += (coarse[i + 1] - coarse[i]).norm();
  }
  if (!closed) discs = M_PI * (std::pow(coarse.front().x(), 2) + std::pow(coarse.back().x(), 2));
  // About n rings of (length / spacing) points with n = 2 pi r_max / spacing, plus the discs;
  // then once more with the spacing scaled by the count that estimate really gives (short
  // segments and fillet arcs add points).
  double spacing = std::sqrt((2 * M_PI * r_max * length + kCapDensity * discs) / vertices);
  auto segments = [&](double s) { return std::max(48, int(std::ceil(2 * M_PI * r_max / s))); };
  auto resampled = [&](double s) { return resample_polyline(swept(profile_at(s)), s, closed); };
  const double rings_estimate = double(resampled(spacing).size()) * segments(spacing);
  spacing *= std::sqrt((rings_estimate + kCapDensity * discs / (spacing * spacing)) / vertices);
  const int n = segments(spacing);
  const Polyline2 profile = resampled(spacing);
  const int rings = int(profile.size());
  Soup soup;
  for (const Eigen::Vector2d& rz : profile)
    for (int j = 0; j < n; ++j) {
      const double angle = 2 * M_PI * j / n;
      soup.add(rz.x() * std::cos(angle), rz.x() * std::sin(angle), rz.y());
    }
  // Stepping along the profile then around the axis turns outward for a counter-clockwise
  // profile: the quad (i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j) faces out.
  for (int i = 0; i < (closed ? rings : rings - 1); ++i)
    for (int j = 0; j < n; ++j) {
      const int i1 = (i + 1) % rings, j1 = (j + 1) % n;
      soup.quad(i * n + j, i * n + j1, i1 * n + j1, i1 * n + j);
    }
  if (!closed) {
    std::vector<int> bottom(n), top(n);
    for (int j = 0; j < n; ++j) bottom[j] = j, top[j] = (rings - 1) * n + j;
    add_disc(bottom, profile.front().y(), spacing, true, soup);
    add_disc(top, profile.back().y(), spacing, false, soup);
  }
  soup.finish(V, F);
}

void rounded_box(const Eigen::Vector3d& half, double radius, int fillet_steps, int vertices, MatrixX3d& V,
                 MatrixX3i& F) {
  QLOSS_CHECK(radius > 0 && radius < half.minCoeff() && fillet_steps >= 1 && vertices > 0,
              "rounded_box: expected 0 < radius < ", half.minCoeff(), " and positive counts, found radius ",
              radius, ", ", fillet_steps, " fillet steps, ", vertices, " vertices");
  const Eigen::Vector3d inner = half.array() - radius;
  // Lattice points per axis: the flat grid's plus 2 fillet_steps; the box surface holds all
  // points of the lattice but its interior ones. Two corrections of the area estimate of the
  // spacing bring the count close to `vertices` (the fillet bands carry fewer points than area).
  auto flat_steps = [&](double e, double s) { return std::max(1, int(std::lround(2 * (e - radius) / s))); };
  auto surface_points = [&](double s) {
    double all = 1, interior = 1;
    for (int a = 0; a < 3; ++a) {
      const double n = flat_steps(half[a], s) + 1 + 2 * fillet_steps;
      all *= n, interior *= n - 2;
    }
    return all - interior;
  };
  double spacing =
      std::sqrt(8 * (half.x() * half.y() + half.y() * half.z() + half.z() * half.x()) / vertices);
  for (int pass = 0; pass < 2; ++pass) spacing *= std::sqrt(surface_points(spacing) / vertices);
  // Lattice coordinates along one axis of half size e: an even grid over the flat part and, at
  // each end, the fillet band, placed at e - radius + radius tan(theta_k) so that the ball's
  // normal turns by even steps theta_k = k pi / (4 fillet_steps) up to the box edge.
  auto axis = [&](double e) {
    const int flat = flat_steps(e, spacing);
    std::vector<double> c;
    for (int k = fillet_steps; k >= 1; --k)
      c.push_back(-(e - radius + radius * std::tan(k * M_PI / (4 * fillet_steps))));
    for (int i = 0; i <= flat; ++i) c.push_back(-(e - radius) + 2 * (e - radius) * i / flat);
    for (int k = 1; k <= fillet_steps; ++k)
      c.push_back(e - radius + radius * std::tan(k * M_PI / (4 * fillet_steps)));
    return c;
  };
  const std::vector<double> c[3] = {axis(half.x()), axis(half.y()), axis(half.z())};
  const int size[3] = {int(c[0].size()), int(c[1].size()), int(c[2].size())};

  // Each surface lattice point of the box, pushed onto the rounded box along the direction from
  // its nearest point of the inner box; numbered the first time a face uses it.
  Soup soup;
  std::vector<int> ids(size_t(size[0]) * size[1] * size[2], -1);
  auto id = [&](const int ix[3]) {
    int& slot = ids[(size_t(ix[0]) * size[1] + ix[1]) * size[2] + ix[2]];
    if (slot < 0) {
      const Eigen::Vector3d q(c[0][ix[0]], c[1][ix[1]], c[2][ix[2]]);
      const Eigen::Vector3d core = q.cwiseMax(-inner).cwiseMin(inner);
      const Eigen::Vector3d p = core + radius * (q - core).normalized();
      slot = soup.add(p.x(), p.y(), p.z());
    }
    return slot;
  };
  // Face a = 0, 1, 2 at its low (side 0) or high end: a grid over axes u, v with u x v = +a.
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side) {
      const int u = (a + 1) % 3, v = (a + 2) % 3;
      for (int iu = 0; iu + 1 < size[u]; ++iu)
        for (int iv = 0; iv + 1 < size[v]; ++iv) {
          int corner[4];
          const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
          for (int k = 0; k < 4; ++k) {
            int ix[3];
            ix[a] = side ? size[a] - 1 : 0, ix[u] = iu + du[k], ix[v] = iv + dv[k];
            corner[k] = id(ix);
          }
          soup.quad(corner[0], corner[1], corner[2], corner[3], side == 0);
        }
    }
  soup.finish(V, F);
}

}  // namespace qloss
