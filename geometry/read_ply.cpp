// read_ply.cpp: the PLY body reader (see read_ply.h; the header is parsed by ply_header.h).
//
// One element loop serves the three formats: it is written once against a "source" of values,
// AsciiSource (tokens with line numbers) or BinarySource (typed bytes in either byte order).
#include "geometry/read_ply.h"

#include <cmath>
#include <vector>

#include "geometry/byte_cursor.h"
#include "core/io/file_bytes.h"
#include "geometry/mesh_builder.h"
#include "geometry/ply_header.h"
#include "geometry/text_cursor.h"

namespace qloss {
namespace {

// A value that must be a whole number (a list length, a vertex index), stored in any type.
template <class Source>
int64_t whole_number(Source& src, PlyType type, const char* what) {
  const double x = src.number(type);
  if (!(std::floor(x) == x && std::abs(x) <= 0x1p53)) src.fail("expected ", what, " (a whole number), found ", x);
  return int64_t(x);
}

struct AsciiSource {
  TextCursor in;

  double number(PlyType) { return in.number("a property value"); }
  void skip(PlyType) {
    if (in.token().empty()) in.fail("expected a property value, found the end of the file");
  }
  // A list's length, refused when the rest of the file cannot hold that many values.
  int64_t length(const PlyProperty& p) {
    const int64_t n = whole_number(*this, p.count_type, "a list length");
    if (n < 0 || uint64_t(n) > (in.remaining() + 1) / 2)
      fail("expected a list length in [0, ", (in.remaining() + 1) / 2, "] (what the rest of the file can hold), found ", n);
    return n;
  }
  template <class... Args>
  [[noreturn]] void fail(const Args&... args) const { in.fail(args...); }
};

struct BinarySource {
  ByteCursor in;
  bool big_endian = false;

  double number(PlyType type) {
    switch (type) {
      case PlyType::Int8: return in.read<int8_t>(big_endian);
      case PlyType::Uint8: return in.read<uint8_t>(big_endian);
      case PlyType::Int16: return in.read<int16_t>(big_endian);
      case PlyType::Uint16: return in.read<uint16_t>(big_endian);
      case PlyType::Int32: return in.read<int32_t>(big_endian);
      case PlyType::Uint32: return in.read<uint32_t>(big_endian);
      case PlyType::Float32: return in.read<float>(big_endian);
      case PlyType::Float64: return in.read<double>(big_endian);
    }
    return 0.0;
  }
  void skip(PlyType type) {
    in.need(ply_type_size(type), "a property value");
    in.pos += ply_type_size(type);
  }
  int64_t length(const PlyProperty& p) {
    const int64_t n = whole_number(*this, p.count_type, "a list length");
    if (n < 0) in.fail("expected a non-negative list length, found ", n);
    in.need(uint64_t(n) * ply_type_size(p.type), "the " + std::to_string(n) + " items of a list");
    return n;
  }
  template <class... Args>
  [[noreturn]] void fail(const Args&... args) const { in.fail(args...); }
};

// What an element contributes to the mesh, found from its name and property names.
struct Roles {
  int xyz[3] = {-1, -1, -1};  // vertex: the properties x, y, z
  int corners = -1;           // face: the vertex index list
};

Roles roles_of(const PlyElement& e, const std::string& path) {
  Roles r;
  const auto fail_here = [&](const auto&... args) { fail(path, ":", e.line, ": ", args...); };
  if (e.name == "vertex") {
    for (int c = 0; c < 3; ++c) {
      const char axis[2] = {char('x' + c), '\0'};
      r.xyz[c] = e.find(axis);
      if (r.xyz[c] < 0 || e.properties[r.xyz[c]].is_list)
        fail_here("expected a scalar property '", axis, "' in element 'vertex'");
    }
  } else if (e.name == "face") {
    r.corners = e.find("vertex_indices") >= 0 ? e.find("vertex_indices") : e.find("vertex_index");
    if (r.corners < 0 || !e.properties[r.corners].is_list)
      fail_here("expected a list property 'vertex_indices' in element 'face'");
  }
  return r;
}

template <class Source>
void read_body(Source& src, const PlyHeader& h, const std::string& path, MeshBuilder& mesh) {
  int64_t nv = 0;  // face indices are checked against the declared vertex count
  int vertex_elements = 0;
  for (const PlyElement& e : h.elements) {
    if (e.name != "vertex") continue;
    if (++vertex_elements > 1) fail(path, ":", e.line, ": expected one element 'vertex', found a second one");
    nv = e.count;
  }
  std::vector<int64_t> corners;
  for (const PlyElement& e : h.elements) {
    const Roles r = roles_of(e, path);
    if (r.xyz[0] >= 0) mesh.xyz.reserve(3 * size_t(e.count));
    if (r.corners >= 0) mesh.tri.reserve(3 * size_t(e.count));
    if (e.properties.empty()) continue;
    for (int64_t i = 0; i < e.count; ++i) {
      const auto fail_item = [&](const auto&... args) { src.fail(e.name, " ", i, ": ", args...); };
      double xyz[3] = {0, 0, 0};
      for (int k = 0; k < int(e.properties.size()); ++k) {
        const PlyProperty& p = e.properties[k];
        if (p.is_list) {
          const int64_t n = src.length(p);
          if (k == r.corners) {
            corners.resize(size_t(n));
            for (int64_t& c : corners) c = whole_number(src, p.type, "a vertex index");
            mesh.add_polygon(corners, nv, fail_item);
          } else {
            for (int64_t j = 0; j < n; ++j) src.skip(p.type);
          }
        } else if (k == r.xyz[0] || k == r.xyz[1] || k == r.xyz[2]) {
          xyz[k == r.xyz[0] ? 0 : k == r.xyz[1] ? 1 : 2] = src.number(p.type);
        } else {
          src.skip(p.type);
        }
      }
      if (r.xyz[0] >= 0) mesh.add_vertex(xyz[0], xyz[1], xyz[2], fail_item);
    }
  }
}

}  // namespace

void read_ply(const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  parse_ply(read_file_bytes(path), path, V, F);
}

void parse_ply(std::string_view bytes, const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  const PlyHeader h = read_ply_header(bytes, path);
  MeshBuilder mesh;
  if (h.format == PlyFormat::Ascii) {
    AsciiSource src{TextCursor{bytes, path, '\0', h.body_offset, h.body_line, h.body_line}};
    read_body(src, h, path, mesh);
  } else {
    BinarySource src{ByteCursor{bytes, path, h.body_offset}, h.format == PlyFormat::BinaryBigEndian};
    read_body(src, h, path, mesh);
  }
  mesh.finish(V, F);
}

}  // namespace qloss
