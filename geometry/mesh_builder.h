// mesh_builder.h: the vertices and faces a reader collects, checked as they arrive.
//
// Every reader funnels its elements through add_vertex and add_polygon, so the rules are the
// same for all formats: coordinates must be finite, a face needs at least 3 vertices, indices
// must name existing vertices, and polygons are fan-triangulated (v0, vk, vk+1). `fail` is the
// reader's own error callable, so messages carry the reader's file position.
#pragma once
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/mesh.h"

namespace qloss {

struct MeshBuilder {
  std::vector<double> xyz;  // 3 #V
  std::vector<int> tri;     // 3 #F

  int64_t vertex_count() const { return static_cast<int64_t>(xyz.size() / 3); }

  template <class Fail>
  void add_vertex(double x, double y, double z, const Fail& fail) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      fail("expected finite vertex coordinates, found (", x, ", ", y, ", ", z, ")");
    xyz.insert(xyz.end(), {x, y, z});
  }

  // corners: the polygon's vertex indices (0-based), checked against [0, vertex_limit).
  template <class Fail>
  void add_polygon(std::span<const int64_t> corners, int64_t vertex_limit, const Fail& fail) {
    if (corners.size() < 3) fail("expected a face with at least 3 vertices, found ", corners.size());
    for (const int64_t i : corners)
      if (i < 0 || i >= vertex_limit)
        fail("expected vertex indices in [0, ", vertex_limit, "), found ", i);
    for (size_t k = 1; k + 1 < corners.size(); ++k)
      tri.insert(tri.end(), {int(corners[0]), int(corners[k]), int(corners[k + 1])});
  }

  // Outputs: V #V by 3, F #F by 3.
  void finish(MatrixX3d& V, MatrixX3i& F) const {
    V = Eigen::Map<const MatrixX3d>(xyz.data(), vertex_count(), 3);
    F = Eigen::Map<const MatrixX3i>(tri.data(), static_cast<Eigen::Index>(tri.size() / 3), 3);
  }
};

}  // namespace qloss
