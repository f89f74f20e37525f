// read_off.h: read an OFF mesh (Geomview Object File Format, ASCII).
//
// Layout: a header keyword ("OFF", or a variant with the prefixes C, N, ST: "COFF", "NOFF",
// "STOFF", ...), the counts "#V #F #E" (on the keyword's line or the next), then one vertex per
// line "x y z ..." and one face per line "n i1 ... in ...". '#' starts a comment anywhere.
// Values after a vertex's coordinates or a face's indices (colours, normals, texture
// coordinates) are ignored; faces with more than 3 vertices are fan-triangulated. Binary OFF
// and 4D/nD OFF are refused.
#pragma once
#include <string>
#include <string_view>

#include "geometry/mesh.h"

namespace qloss {

// Outputs: V #V by 3 positions, F #F by 3 triangles.
void read_off(const std::string& path, MatrixX3d& V, MatrixX3i& F);

// The same from the file's bytes already in memory; `path` only names them in errors.
void parse_off(std::string_view bytes, const std::string& path, MatrixX3d& V, MatrixX3i& F);

}  // namespace qloss
