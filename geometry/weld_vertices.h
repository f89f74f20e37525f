// weld_vertices.h: merge vertices whose three coordinates are exactly equal.
//
// STL stores every triangle corner separately, and meshes from elsewhere may repeat vertices;
// welding turns such a soup back into an indexed mesh. Equality is exact (0.0 and -0.0 are
// equal); no tolerance is applied, so distinct points are never merged. VertexWelder welds
// positions as they arrive (a reader's corners, without storing them all first), in about 40
// bytes per distinct position (its coordinates and an index_table.h slot or two).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/index_table.h"
#include "geometry/mesh.h"

namespace qloss {

class VertexWelder {
 public:
  VertexWelder();
  VertexWelder(const VertexWelder&) = delete;  // the table reads this object's xyz
  VertexWelder& operator=(const VertexWelder&) = delete;
  // The index of (x, y, z) among the distinct positions added so far, in order of first appearance.
  int add(double x, double y, double z);
  // The distinct positions, 3 per vertex, each as it first appeared.
  std::vector<double> xyz;

 private:
  struct Hash {
    const std::vector<double>* xyz;
    uint64_t operator()(int i) const;
  };
  struct Equal {
    const std::vector<double>* xyz;
    bool operator()(int i, int j) const;
  };
  IndexTable<Hash, Equal> table_;
};

// Inputs:
//   V  #V by 3 vertex positions
// Outputs:
//   U  #U by 3 distinct positions, in the order of their first appearance in V
//   J  #V: vertex v of V is row J(v) of U
void weld_vertices(const MatrixX3d& V, MatrixX3d& U, Eigen::VectorXi& J);

}  // namespace qloss
