// read_obj.h: read a Wavefront OBJ mesh with tinyobjloader.
//
// Only positions ("v x y z") and faces ("f i j k ...", with optional /vt/vn parts) are kept;
// polygons are fan-triangulated. Indices are 1-based, and negative ones count back from the
// last vertex defined so far (the OBJ rule). tinyobjloader silently reads a malformed number
// as 0, so every "v" line is first checked to hold three finite numbers; every error names the
// file and the line.
#pragma once
#include <string>
#include <string_view>

#include "geometry/mesh.h"

namespace qloss {

// Outputs: V #V by 3 positions, F #F by 3 triangles.
void read_obj(const std::string& path, MatrixX3d& V, MatrixX3i& F);

// The same from the file's bytes already in memory; `path` only names them in errors.
void parse_obj(std::string_view bytes, const std::string& path, MatrixX3d& V, MatrixX3i& F);

}  // namespace qloss
