// compare/mesh_topology.cpp: see mesh_topology.h.
#include "losses/compare/mesh_topology.h"

#include "core/error.h"
#include "geometry/adjacency.h"

namespace qloss {

// Lists of lists -> (start offsets, flat values).
static void to_csr(const std::vector<std::vector<int>>& lists, std::vector<int32_t>& start,
                   std::vector<int32_t>& values) {
  start.assign(1, 0);
  values.clear();
  for (const auto& l : lists) {
    values.insert(values.end(), l.begin(), l.end());
    start.push_back(int32_t(values.size()));
  }
}

MeshTopology mesh_topology(const MatrixX3i& F, int64_t vertex_count) {
  MeshTopology m;
  m.faces.assign(F.data(), F.data() + F.size());
  to_csr(vertex_faces(F, vertex_count), m.face_start, m.face_ids);
  to_csr(vertex_adjacency(F, vertex_count), m.ring_start, m.ring);
  return m;
}

void check_topology(const std::vector<MeshTopology>& meshes, int64_t B, int64_t N, const char* what) {
  QLOSS_CHECK(int64_t(meshes.size()) == B, what, ": ", meshes.size(), " meshes for a batch of ", B);
  for (size_t b = 0; b < meshes.size(); ++b) {
    const MeshTopology& m = meshes[b];
    QLOSS_CHECK(m.vertex_count() == N && int64_t(m.ring_start.size()) == N + 1, what, ": mesh ", b, " has ",
                m.vertex_count(), " vertices, the points have ", N);
    for (int32_t v : m.faces) QLOSS_CHECK(v >= 0 && v < N, what, ": mesh ", b, " has a face index ", v, " out of range");
    for (int32_t v : m.ring) QLOSS_CHECK(v >= 0 && v < N, what, ": mesh ", b, " has a neighbour index ", v, " out of range");
    for (int32_t f : m.face_ids)
      QLOSS_CHECK(f >= 0 && 3 * int64_t(f) < int64_t(m.faces.size()), what, ": mesh ", b, " has a face id ", f,
                  " out of range");
    for (int64_t t = 0; t < N; ++t)
      QLOSS_CHECK(m.face_start[size_t(t) + 1] > m.face_start[size_t(t)], what, ": vertex ", t, " of mesh ", b,
                  " has no incident face");
  }
}

}  // namespace qloss
