// mesh_counts.h: how big a mesh file is — its vertex and triangle counts — found without loading
// it, so that a mesh that cannot fit in memory is refused before it is read
// (tools/prep/prep_memory.h).
//
// From the header where the format has one: binary STL's triangle count (3 stored corners per
// triangle), PLY's "vertex" and "face" element counts (ply_header.h, read from the file's first
// 64 KiB), OFF's vertex and face counts. OBJ and ASCII STL have no header: their lines are
// counted in one pass over the file, 1 MiB at a time: an OBJ "v" line is a vertex and an "f"
// line of k corners is k − 2 triangles (its fan, mesh_builder.h); an ASCII STL "facet" line is a
// triangle of 3 corners. PLY and OFF polygons count as one triangle each, so a quad mesh's
// triangles are undercounted by half. A header that does not parse gives counts of 0: the
// reader names the problem when it reads the file.
#pragma once
#include <cstdint>
#include <string>

namespace qloss {

struct MeshCounts {
  uint64_t file_bytes = 0;
  uint64_t vertices = 0;   // as stored: STL stores 3 corners per triangle (welded when read)
  uint64_t triangles = 0;
};

// Throws qloss::Error naming the file when it cannot be opened or has no mesh extension.
MeshCounts mesh_counts(const std::string& path);

}  // namespace qloss
