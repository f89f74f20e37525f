// read_off.cpp: the OFF reader (see read_off.h).
#include "geometry/read_off.h"

#include <climits>
#include <vector>

#include "core/io/file_bytes.h"
#include "geometry/mesh_builder.h"
#include "geometry/text_cursor.h"

namespace qloss {
namespace {

// "OFF" with any of the optional prefixes ST, C, N in that order (Geomview's off(5)).
bool is_off_keyword(std::string_view t) {
  for (const std::string_view prefix : {"ST", "C", "N"})
    if (t.starts_with(prefix)) t.remove_prefix(prefix.size());
  return t == "OFF";
}

}  // namespace

void read_off(const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  parse_off(read_file_bytes(path), path, V, F);
}

void parse_off(std::string_view bytes, const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  TextCursor in{bytes, path, '#'};
  const std::string_view keyword = in.token();
  if (!is_off_keyword(keyword)) in.fail("expected the OFF header keyword, found ", quoted(keyword));
  const int64_t nv = in.integer("the vertex count", 0, INT_MAX);
  const int64_t nf = in.integer("the face count", 0, INT_MAX);
  in.integer("the edge count", 0, INT64_MAX);
  in.skip_line();
  // The shortest vertex line is "0 0 0\n" (6 bytes); a face line has at least its count ("3\n").
  const uint64_t least = uint64_t(nv) * 6 + uint64_t(nf) * 2;
  if (least > in.remaining() + 1)
    in.fail("the header declares ", nv, " vertices and ", nf, " faces, which need at least ", least,
            " bytes, but only ", in.remaining(), " bytes follow");

  MeshBuilder mesh;
  mesh.xyz.reserve(3 * size_t(nv));
  mesh.tri.reserve(3 * size_t(nf));
  const auto fail = [&](const auto&... args) { in.fail(args...); };
  for (int64_t v = 0; v < nv; ++v) {
    const double x = in.number("a vertex x coordinate");
    const double y = in.number("a vertex y coordinate");
    const double z = in.number("a vertex z coordinate");
    mesh.add_vertex(x, y, z, fail);
    in.skip_line();
  }
  std::vector<int64_t> corners;
  for (int64_t f = 0; f < nf; ++f) {
    // Each index needs at least 2 bytes ("0 "), which bounds the polygon before it is stored.
    const int64_t n = in.integer("a face's vertex count", 0, int64_t(in.remaining() / 2));
    corners.resize(size_t(n));
    for (int64_t& i : corners) i = in.integer("a vertex index", INT64_MIN, INT64_MAX);
    mesh.add_polygon(corners, nv, fail);
    in.skip_line();
  }
  mesh.finish(V, F);
}

}  // namespace qloss
