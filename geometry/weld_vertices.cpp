// weld_vertices.cpp: exact vertex welding (see weld_vertices.h).
#include "geometry/weld_vertices.h"

#include <array>
#include <bit>
#include <cstdint>
#include <unordered_map>

#include "core/rng.h"

namespace qloss {
namespace {

// A vertex key: the bit patterns of its coordinates, with -0.0 folded onto 0.0.
using Key = std::array<uint64_t, 3>;

struct KeyHash {
  size_t operator()(const Key& k) const {
    return static_cast<size_t>(splitmix64(k[0] ^ splitmix64(k[1] ^ splitmix64(k[2]))));
  }
};

Key key_of(const Eigen::RowVector3d& p) {
  Key k;
  for (int c = 0; c < 3; ++c) k[c] = std::bit_cast<uint64_t>(p[c] == 0.0 ? 0.0 : p[c]);
  return k;
}

}  // namespace

void weld_vertices(const MatrixX3d& V, MatrixX3d& U, Eigen::VectorXi& J) {
  std::unordered_map<Key, int, KeyHash> first;  // key -> row of U
  first.reserve(static_cast<size_t>(V.rows()));
  J.resize(V.rows());
  std::vector<Eigen::Index> kept;  // rows of V that start a new vertex of U
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const auto [it, inserted] = first.try_emplace(key_of(V.row(v)), static_cast<int>(kept.size()));
    if (inserted) kept.push_back(v);
    J(v) = it->second;
  }
  U.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t u = 0; u < kept.size(); ++u) U.row(static_cast<Eigen::Index>(u)) = V.row(kept[u]);
}

}  // namespace qloss
