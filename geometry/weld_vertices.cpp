// weld_vertices.cpp: exact vertex welding (see weld_vertices.h).
#include "geometry/weld_vertices.h"

#include <bit>

#include "core/rng.h"

namespace qloss {
namespace {

// A coordinate's bit pattern, with -0.0 folded onto 0.0.
uint64_t bits_of(double x) { return std::bit_cast<uint64_t>(x == 0.0 ? 0.0 : x); }

}  // namespace

// Position i is xyz[3i..3i+2]; while add() looks up a new position, it sits at the end of xyz.
uint64_t VertexWelder::Hash::operator()(int i) const {
  const double* p = xyz->data() + 3 * size_t(i);
  return splitmix64(bits_of(p[0]) ^ splitmix64(bits_of(p[1]) ^ splitmix64(bits_of(p[2]))));
}

bool VertexWelder::Equal::operator()(int i, int j) const {
  const double *p = xyz->data() + 3 * size_t(i), *q = xyz->data() + 3 * size_t(j);
  return bits_of(p[0]) == bits_of(q[0]) && bits_of(p[1]) == bits_of(q[1]) && bits_of(p[2]) == bits_of(q[2]);
}

VertexWelder::VertexWelder() : table_(Hash{&xyz}, Equal{&xyz}) {}
int VertexWelder::add(double x, double y, double z) {
  const int fresh = int(xyz.size() / 3);
  xyz.insert(xyz.end(), {x, y, z});
  const int found = table_.find_or_insert(fresh);
  if (found != fresh) xyz.resize(xyz.size() - 3);
  return found;
}

void weld_vertices(const MatrixX3d& V, MatrixX3d& U, Eigen::VectorXi& J) {
  VertexWelder welder;
  J.resize(V.rows());
  for (Eigen::Index v = 0; v < V.rows(); ++v) J(v) = welder.add(V(v, 0), V(v, 1), V(v, 2));
  U = Eigen::Map<const MatrixX3d>(welder.xyz.data(), Eigen::Index(welder.xyz.size() / 3), 3);
}

}  // namespace qloss
