// read_stl.cpp: the STL reader (see read_stl.h).
#include "geometry/read_stl.h"

#include <cmath>
#include <cstring>
#include <vector>

#include "geometry/byte_cursor.h"
#include "core/io/file_bytes.h"
#include "geometry/text_cursor.h"
#include "geometry/weld_vertices.h"

namespace qloss {
namespace {

constexpr uint64_t kHeaderBytes = 84;  // 80-byte header and the uint32 triangle count
constexpr uint64_t kRecordBytes = 50;  // normal, 3 corners, attribute

// Corners of a binary STL: #corners by 3, three rows per triangle.
MatrixX3d binary_corners(std::string_view bytes, const std::string& path) {
  ByteCursor in{bytes, path};
  in.need(kHeaderBytes, "the 80-byte header and the triangle count");
  in.pos = 80;
  const uint64_t n = in.read<uint32_t>(false);
  in.need(n * kRecordBytes, std::to_string(n) + " triangles of 50 bytes (the count at byte 80)");
  MatrixX3d C(3 * n, 3);
  for (uint64_t t = 0; t < n; ++t) {
    const size_t record = in.pos;
    in.pos += 12;  // facet normal
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) C(3 * t + k, c) = in.read<float>(false);
    if (!C.middleRows(3 * t, 3).allFinite()) {
      in.pos = record;
      in.fail("expected finite corner coordinates in triangle ", t);
    }
    in.pos += 2;  // attribute byte count
  }
  return C;
}

// Corners of an ASCII STL: #corners by 3, three rows per facet.
MatrixX3d ascii_corners(std::string_view bytes, const std::string& path) {
  TextCursor in{bytes, path};
  std::vector<double> xyz;
  in.expect("solid");
  in.skip_line();  // the solid's name
  while (true) {
    const std::string_view word = in.token();
    if (word == "endsolid") {
      in.skip_line();
      if (in.at_end()) break;
      in.expect("solid");
      in.skip_line();
      continue;
    }
    if (word != "facet") in.fail("expected 'facet' or 'endsolid', found ", quoted(word));
    in.expect("normal");
    for (int c = 0; c < 3; ++c) in.token();  // the normal is recomputed from the corners
    in.expect("outer");
    in.expect("loop");
    for (int k = 0; k < 3; ++k) {
      in.expect("vertex");
      for (int c = 0; c < 3; ++c) xyz.push_back(in.number("a vertex coordinate"));
    }
    in.expect("endloop");
    in.expect("endfacet");
  }
  return Eigen::Map<const MatrixX3d>(xyz.data(), Eigen::Index(xyz.size() / 3), 3);
}

bool is_ascii(std::string_view bytes) {
  if (bytes.size() < 5 || std::memcmp(bytes.data(), "solid", 5) != 0) return false;
  if (bytes.size() < kHeaderBytes) return true;
  ByteCursor count{bytes, ""};
  count.pos = 80;
  return bytes.size() != kHeaderBytes + kRecordBytes * count.read<uint32_t>(false);
}

}  // namespace

void read_stl(const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  parse_stl(read_file_bytes(path), path, V, F);
}

void parse_stl(std::string_view bytes, const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  const MatrixX3d C = is_ascii(bytes) ? ascii_corners(bytes, path) : binary_corners(bytes, path);
  Eigen::VectorXi J;
  weld_vertices(C, V, J);
  F = Eigen::Map<const MatrixX3i>(J.data(), C.rows() / 3, 3);
}

}  // namespace qloss
