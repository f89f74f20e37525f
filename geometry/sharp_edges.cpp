// sharp_edges.cpp: sharp edges by dihedral angle, corners, samples along edges (see sharp_edges.h).
#include "geometry/sharp_edges.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "geometry/check_mesh.h"
#include "geometry/normals.h"

namespace qloss {
namespace {

// One side of one face: the edge (a, b) with a < b, and whether the face runs a → b.
struct Side {
  int a, b, face;
  bool forward;
  bool operator<(const Side& o) const { return a != o.a ? a < o.a : b != o.b ? b < o.b : face < o.face; }
};

// Angle in degrees between unit normals n and m, accurate near 0 and 180.
double angle_between(const Eigen::RowVector3d& n, const Eigen::RowVector3d& m) {
  return std::atan2(n.cross(m).norm(), n.dot(m)) * 180.0 / std::numbers::pi;
}

}  // namespace

SharpEdges sharp_edges(const MatrixX3d& V, const MatrixX3i& F, const SharpEdgeOptions& options) {
  check_faces(F, V.rows(), "sharp_edges");
  QLOSS_CHECK(options.angle_deg > 0.0 && options.angle_deg <= 180.0,
              "sharp_edges: expected an angle in (0, 180] degrees, got ", options.angle_deg);
  const MatrixX3d N = face_normals(V, F);
  std::vector<Side> sides;
  sides.reserve(size_t(3 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (N.row(f).isZero(0.0)) continue;  // zero area: no normal, left out
    for (int k = 0; k < 3; ++k) {
      const int u = F(f, k), v = F(f, (k + 1) % 3);
      sides.push_back({std::min(u, v), std::max(u, v), int(f), u < v});
    }
  }
  std::sort(sides.begin(), sides.end());
  std::vector<int> pairs, counts;
  std::vector<double> angles;
  for (size_t i = 0; i < sides.size();) {
    size_t j = i;
    while (j < sides.size() && sides[j].a == sides[i].a && sides[j].b == sides[i].b) ++j;
    const int count = int(j - i);
    double angle = std::numeric_limits<double>::quiet_NaN();
    bool sharp = count == 1 ? options.boundary : options.non_manifold;
    if (count == 2) {
      const double flip = sides[i].forward == sides[i + 1].forward ? -1.0 : 1.0;
      angle = angle_between(N.row(sides[i].face), flip * N.row(sides[i + 1].face));
      sharp = angle >= options.angle_deg;
    }
    if (sharp) {
      pairs.insert(pairs.end(), {sides[i].a, sides[i].b});
      counts.push_back(count);
      angles.push_back(angle);
    }
    i = j;
  }
  SharpEdges s;
  const Eigen::Index n = Eigen::Index(counts.size());
  s.E = Eigen::Map<const MatrixX2i>(pairs.data(), n, 2);
  s.faces = Eigen::Map<const Eigen::VectorXi>(counts.data(), n);
  s.angle_deg = Eigen::Map<const Eigen::VectorXd>(angles.data(), n);
  std::vector<int> degree(size_t(V.rows()), 0), corners;
  for (int v : pairs) ++degree[size_t(v)];
  for (size_t v = 0; v < degree.size(); ++v)
    if (degree[v] >= 3) corners.push_back(int(v));
  s.corners = Eigen::Map<const Eigen::VectorXi>(corners.data(), Eigen::Index(corners.size()));
  return s;
}

SharpSamples edge_samples(const MatrixX3d& V, const MatrixX2i& E, double spacing) {
  QLOSS_CHECK(std::isfinite(spacing) && spacing > 0.0, "edge_samples: expected a spacing > 0, got ", spacing);
  QLOSS_CHECK(E.size() == 0 || (E.minCoeff() >= 0 && E.maxCoeff() < V.rows()),
              "edge_samples: the edges name vertices outside the ", V.rows(), " given");
  std::vector<Eigen::Index> per_edge(size_t(E.rows()));
  Eigen::Index total = 0;
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    const double length = (V.row(E(e, 1)) - V.row(E(e, 0))).norm();
    per_edge[size_t(e)] = std::max<Eigen::Index>(1, Eigen::Index(std::ceil(length / spacing)));
    total += per_edge[size_t(e)];
  }
  SharpSamples s;
  s.points.resize(total, 3);
  s.edge.resize(total);
  Eigen::Index row = 0;
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    const Eigen::RowVector3d a = V.row(E(e, 0)), d = V.row(E(e, 1)) - a;
    const Eigen::Index n = per_edge[size_t(e)];
    for (Eigen::Index k = 0; k < n; ++k, ++row) {
      s.points.row(row) = a + (double(k) + 0.5) / double(n) * d;
      s.edge(row) = int(e);
    }
  }
  s.corners.resize(0, 3);
  return s;
}

SharpSamples sharp_edge_samples(const MatrixX3d& V, const SharpEdges& sharp, double spacing) {
  SharpSamples s = edge_samples(V, sharp.E, spacing);
  QLOSS_CHECK(sharp.corners.size() == 0 || (sharp.corners.minCoeff() >= 0 && sharp.corners.maxCoeff() < V.rows()),
              "sharp_edge_samples: the corners name vertices outside the ", V.rows(), " given");
  s.corners.resize(sharp.corners.size(), 3);
  for (Eigen::Index c = 0; c < sharp.corners.size(); ++c) s.corners.row(c) = V.row(sharp.corners(c));
  return s;
}

double bounding_box_diagonal(const MatrixX3d& V) {
  return V.rows() == 0 ? 0.0 : (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

}  // namespace qloss
