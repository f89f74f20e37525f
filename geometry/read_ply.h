// read_ply.h: read a PLY mesh or point cloud (ASCII, binary little-endian, binary big-endian).
//
// The element "vertex" must have scalar properties x, y, z (of any numeric type); the element
// "face", when present, must have a list property "vertex_indices" (or "vertex_index"), whose
// lengths and indices may be stored in any type but must be whole numbers. Polygons are fan-triangulated. All other properties and elements (normals,
// colours, edges, materials, ...) are read past and dropped. The header format is described in
// ply_header.h.
#pragma once
#include <string>
#include <string_view>

#include "geometry/mesh.h"

namespace qloss {

// Outputs: V #V by 3 positions, F #F by 3 triangles (0 rows for a point cloud).
void read_ply(const std::string& path, MatrixX3d& V, MatrixX3i& F);

// The same from the file's bytes already in memory; `path` only names them in errors.
void parse_ply(std::string_view bytes, const std::string& path, MatrixX3d& V, MatrixX3i& F);

}  // namespace qloss
