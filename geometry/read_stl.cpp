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

// The welded mesh of the corners read so far: corners are welded as they are read, so the
// #corners by 3 soup is never stored.
struct StlMesh {
  VertexWelder welder;
  std::vector<int> tri;  // 3 per triangle, indexing welder.xyz

  void add(const double (&corners)[9]) {
    for (int k = 0; k < 3; ++k) tri.push_back(welder.add(corners[3 * k], corners[3 * k + 1], corners[3 * k + 2]));
  }
};

void binary_triangles(std::string_view bytes, const std::string& path, StlMesh& mesh) {
  ByteCursor in{bytes, path};
  in.need(kHeaderBytes, "the 80-byte header and the triangle count");
  in.pos = 80;
  const uint64_t n = in.read<uint32_t>(false);
  in.need(n * kRecordBytes, std::to_string(n) + " triangles of 50 bytes (the count at byte 80)");
  mesh.tri.reserve(3 * n);
  for (uint64_t t = 0; t < n; ++t) {
    const size_t record = in.pos;
    in.pos += 12;  // facet normal
    double corners[9];
    for (double& c : corners) c = in.read<float>(false);
    for (const double c : corners)
      if (!std::isfinite(c)) {
        in.pos = record;
        in.fail("expected finite corner coordinates in triangle ", t);
      }
    mesh.add(corners);
    in.pos += 2;  // attribute byte count
  }
}

void ascii_triangles(std::string_view bytes, const std::string& path, StlMesh& mesh) {
  TextCursor in{bytes, path};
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
    double corners[9];
    for (int k = 0; k < 3; ++k) {
      in.expect("vertex");
      for (int c = 0; c < 3; ++c) corners[3 * k + c] = in.number("a vertex coordinate");
    }
    mesh.add(corners);
    in.expect("endloop");
    in.expect("endfacet");
  }
}

}  // namespace

bool stl_is_ascii(std::string_view head, uint64_t file_size) {
  if (head.size() < 5 || std::memcmp(head.data(), "solid", 5) != 0) return false;
  if (head.size() < kHeaderBytes) return true;
  ByteCursor count{head, ""};
  count.pos = 80;
  return file_size != kHeaderBytes + kRecordBytes * count.read<uint32_t>(false);
}

void read_stl(const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  parse_stl(read_file_bytes(path), path, V, F);
}

void parse_stl(std::string_view bytes, const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  StlMesh mesh;
  if (stl_is_ascii(bytes, bytes.size()))
    ascii_triangles(bytes, path, mesh);
  else
    binary_triangles(bytes, path, mesh);
  V = Eigen::Map<const MatrixX3d>(mesh.welder.xyz.data(), Eigen::Index(mesh.welder.xyz.size() / 3), 3);
  F = Eigen::Map<const MatrixX3i>(mesh.tri.data(), Eigen::Index(mesh.tri.size() / 3), 3);
}

}  // namespace qloss
