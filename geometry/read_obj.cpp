// read_obj.cpp: the OBJ reader (see read_obj.h). The one translation unit that compiles
// tinyobjloader.
#define TINYOBJLOADER_IMPLEMENTATION
#define TINYOBJLOADER_USE_DOUBLE
#include <tiny_obj_loader.h>

#include "geometry/read_obj.h"

#include <algorithm>
#include <climits>
#include <istream>
#include <streambuf>
#include <vector>

#include "core/error.h"
#include "core/io/file_bytes.h"
#include "geometry/mesh_builder.h"
#include "geometry/text_cursor.h"

namespace qloss {
namespace {

// An istream over bytes already in memory (tinyobjloader reads from a stream).
struct MemoryBuffer : std::streambuf {
  explicit MemoryBuffer(std::string_view bytes) {
    char* begin = const_cast<char*>(bytes.data());
    setg(begin, begin, begin + bytes.size());
  }
};

// Splits like tinyobjloader's safeGetline (lines end at \n, \r or \r\n) and calls
// visit(line_number, line) with leading blanks removed and, as tinyobjloader reads lines as C
// strings, cut at a NUL byte.
template <class Visit>
void for_each_line(std::string_view bytes, Visit&& visit) {
  int64_t number = 0;
  size_t pos = 0;
  while (pos < bytes.size()) {
    size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n' && bytes[end] != '\r') ++end;
    std::string_view line = bytes.substr(pos, end - pos);
    line = line.substr(0, line.find('\0'));
    line.remove_prefix(std::min(line.find_first_not_of(" \t"), line.size()));
    visit(++number, line);
    pos = end + (end + 1 < bytes.size() && bytes[end] == '\r' && bytes[end + 1] == '\n' ? 2 : 1);
  }
}

bool starts_element(std::string_view line, char kind) {
  return line.size() >= 2 && line[0] == kind && (line[1] == ' ' || line[1] == '\t');
}

// What check_lines reads itself: the coordinates of every "v" line, and how many "f" lines and
// triangles (a face of k corners is k - 2) there are.
struct ObjLines {
  std::vector<double> xyz;  // 3 #V
  int64_t faces = 0, triangles = 0;
};

// The line number of the face-th "f" line (0-based), found again for a message: the lines of
// the faces are not stored (8 bytes per face).
int64_t face_line(std::string_view bytes, int64_t face) {
  int64_t found = 0, seen = 0;
  for_each_line(bytes, [&](int64_t number, std::string_view line) {
    if (starts_element(line, 'f') && seen++ == face) found = number;
  });
  return found;
}

// Checks what tinyobjloader does not: each "v" line has three finite numbers and each "f" line
// at least three vertices, each starting with an integer in the int range (tinyobjloader reads it
// with atoi, which would wrap 4294967297 to 1, and read "1x" as 1). The coordinates are kept:
// tinyobjloader's own number parser reads "0e+400" as NaN (0 times 10^400), so the mesh takes
// the values parsed here, and only the order of the elements from tinyobjloader.
ObjLines check_lines(std::string_view bytes, const std::string& path) {
  ObjLines lines;
  for_each_line(bytes, [&](int64_t number, std::string_view line) {
    const bool vertex = starts_element(line, 'v');
    if (!vertex && !starts_element(line, 'f')) return;
    TextCursor words{line.substr(2), path, '\0', 0, number, number};
    if (!vertex) {
      int corners = 0;
      for (std::string_view corner = words.token(); !corner.empty(); corner = words.token(), ++corners) {
        const std::string_view index = corner.substr(0, corner.find('/'));  // i, i/j, i//k, i/j/k
        int64_t i = 0;
        if (!parse_int64(index, i) || i < INT_MIN || i > INT_MAX)
          words.fail("expected a vertex index (an integer in [", INT_MIN, ", ", INT_MAX, "]), found ", quoted(index));
      }
      if (corners < 3) words.fail("expected a face with at least 3 vertices, found ", corners);
      ++lines.faces;
      lines.triangles += corners - 2;
      return;
    }
    for (const std::string_view what : {"the vertex x coordinate", "the vertex y coordinate", "the vertex z coordinate"})
      lines.xyz.push_back(words.number(what));
  });
  return lines;
}

// The mesh takes check_lines' coordinates (mesh.xyz) once tinyobjloader has found as many
// vertices; until then `vertices` counts them, so a face's negative indices count back from there.
struct ObjState {
  std::string path;
  std::string_view bytes;  // the file, to find a face's line for a message
  ObjLines lines;          // coordinates and counts
  MeshBuilder mesh;
  int64_t vertices = 0, faces_seen = 0;
  std::vector<int64_t> corners;
};

void on_vertex(void* user, double, double, double, double) {
  ObjState& s = *static_cast<ObjState*>(user);
  QLOSS_CHECK(3 * size_t(s.vertices) < s.lines.xyz.size(), s.path, ": tinyobjloader found a vertex that is not a 'v' line");
  ++s.vertices;
}

void on_face(void* user, tinyobj::index_t* indices, int count) {
  ObjState& s = *static_cast<ObjState*>(user);
  QLOSS_CHECK(s.faces_seen < s.lines.faces, s.path, ": tinyobjloader found a face after line ",
              s.lines.faces == 0 ? 0 : face_line(s.bytes, s.lines.faces - 1), " that is not an 'f' line");
  const int64_t face = s.faces_seen++;
  const auto fail_here = [&](const auto&... args) { fail(s.path, ":", face_line(s.bytes, face), ": ", args...); };
  const int64_t defined = s.vertices;
  s.corners.resize(size_t(count));
  for (int k = 0; k < count; ++k) {
    const int i = indices[k].vertex_index;
    if (i == 0) fail_here("expected a vertex index (1-based, or negative to count back), found 0 or a non-number");
    s.corners[k] = i > 0 ? i - 1 : defined + i;
  }
  s.mesh.add_polygon(s.corners, defined, fail_here);
}

}  // namespace

void read_obj(const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  parse_obj(read_file_bytes(path), path, V, F);
}

void parse_obj(std::string_view bytes, const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  ObjState state;
  state.path = path;
  state.bytes = bytes;
  state.lines = check_lines(bytes, path);
  state.mesh.tri.reserve(3 * size_t(state.lines.triangles));
  MemoryBuffer buffer(bytes);
  std::istream in(&buffer);
  tinyobj::callback_t callbacks;
  callbacks.vertex_cb = on_vertex;
  callbacks.index_cb = on_face;
  std::string warn, err;
  if (!tinyobj::LoadObjWithCallback(in, callbacks, &state, nullptr, &warn, &err))
    fail(path, ": tinyobjloader failed: ", err);
  state.lines.xyz.resize(3 * size_t(state.vertices));  // tinyobjloader found every 'v' line (else on_vertex failed)
  state.mesh.xyz = std::move(state.lines.xyz);
  state.mesh.finish(V, F);
}

}  // namespace qloss
