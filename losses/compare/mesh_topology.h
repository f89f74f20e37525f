// compare/mesh_topology.h: a mesh's faces and per-vertex incidence as flat arrays — what the
// comparison losses (surface, normal) read of the input mesh besides its vertices.
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/mesh.h"

namespace qloss {

struct MeshTopology {
  std::vector<int32_t> faces;                 // #F * 3 vertex indices
  std::vector<int32_t> face_start, face_ids;  // faces incident to t: face_ids[face_start[t] .. face_start[t + 1])
  std::vector<int32_t> ring_start, ring;      // 1-ring neighbours of t: ring[ring_start[t] .. ring_start[t + 1])
  int64_t vertex_count() const { return int64_t(face_start.size()) - 1; }
};

// The topology of a mesh with `vertex_count` vertices and faces F (#F by 3); lists sorted.
MeshTopology mesh_topology(const MatrixX3i& F, int64_t vertex_count);

// Throws unless there are B topologies, each over N vertices with valid indices; `what` names the loss.
void check_topology(const std::vector<MeshTopology>& meshes, int64_t B, int64_t N, const char* what);

}  // namespace qloss
