// write_obj.h: write a triangle mesh as a Wavefront OBJ file.
//
// "v x y z" lines with 17 significant digits (enough to read back the same doubles with a
// correctly rounded parser), then "f i j k" lines with 1-based indices.
#pragma once
#include <string>

#include "geometry/mesh.h"

namespace qloss {

// Inputs: path, V #V by 3 positions, F #F by 3 triangles (indices into V).
void write_obj(const std::string& path, const MatrixX3d& V, const MatrixX3i& F);

}  // namespace qloss
