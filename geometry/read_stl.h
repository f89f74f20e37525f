// read_stl.h: read an STL mesh (ASCII or binary) and weld its corners into shared vertices.
//
// STL stores each triangle's three corners separately. Corners with exactly equal coordinates
// are welded (weld_vertices.h), vertices numbered in the order of their first appearance, so
// the result is deterministic and an indexed mesh. Facet normals are ignored.
//
// Binary: an 80-byte header, a uint32 triangle count n, then n records of 50 bytes (normal,
// three corners as float32 little-endian, a uint16 attribute); bytes after the last record are
// ignored. A file is ASCII when it starts with "solid" and its size is not exactly 84 + 50 n
// (binary headers may start with "solid" too). ASCII: "solid name", then per triangle
// "facet normal nx ny nz / outer loop / vertex x y z (3 times) / endloop / endfacet", then
// "endsolid name"; several solids may follow one another.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

#include "geometry/mesh.h"

namespace qloss {

// Outputs: V #V by 3 welded positions, F #F by 3 triangles (one per facet, in file order).
void read_stl(const std::string& path, MatrixX3d& V, MatrixX3i& F);

// The same from the file's bytes already in memory; `path` only names them in errors.
void parse_stl(std::string_view bytes, const std::string& path, MatrixX3d& V, MatrixX3i& F);

// Whether a file of file_size bytes that starts with `head` (at least its first 84 bytes, or all
// of a shorter file) is ASCII by the rule above.
bool stl_is_ascii(std::string_view head, uint64_t file_size);

}  // namespace qloss
