// read_mesh.h: read a triangle mesh from any supported file, chosen by its extension.
//
// .obj (read_obj.h), .ply (read_ply.h), .off (read_off.h) and .stl (read_stl.h), compared
// case-insensitively. Polygons are fan-triangulated; only positions and faces are kept. Any
// problem with the file throws qloss::Error naming the file and the line or byte offset.
#pragma once
#include <string>

#include "geometry/mesh.h"

namespace qloss {

// Inputs:
//   path  file to read; its extension picks the reader
// Outputs:
//   V  #V by 3 vertex positions
//   F  #F by 3 triangles (0-based indices into V); empty for a PLY point cloud
void read_mesh(const std::string& path, MatrixX3d& V, MatrixX3i& F);

// The extension that picks the reader, lower-cased with its dot (".obj"); "" when there is none.
std::string mesh_extension(const std::string& path);

}  // namespace qloss
