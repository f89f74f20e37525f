// read_obj.cpp: the OBJ reader (see read_obj.h). The one translation unit that compiles
// tinyobjloader.
#define TINYOBJLOADER_IMPLEMENTATION
#define TINYOBJLOADER_USE_DOUBLE
#include <tiny_obj_loader.h>

#include "geometry/read_obj.h"

#include <algorithm>
#include <istream>
#include <streambuf>
#include <vector>

#include "core/error.h"
#include "geometry/file_bytes.h"
#include "geometry/mesh_builder.h"
#include "geometry/text_cursor.h"

namespace qloss {
namespace {

// An istream over bytes already in memory (tinyobjloader reads from a stream).
struct MemoryBuffer : std::streambuf {
  explicit MemoryBuffer(const std::string& bytes) {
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

// Checks what tinyobjloader does not: each "v" line has three finite numbers and each "f" line
// at least three vertices. Returns the line number of every "f" line, in order.
std::vector<int64_t> check_lines(std::string_view bytes, const std::string& path) {
  std::vector<int64_t> face_lines;
  for_each_line(bytes, [&](int64_t number, std::string_view line) {
    const bool vertex = starts_element(line, 'v');
    if (!vertex && !starts_element(line, 'f')) return;
    TextCursor words{line.substr(2), path, '\0', 0, number, number};
    if (!vertex) {
      int corners = 0;
      while (!words.token().empty()) ++corners;
      if (corners < 3) words.fail("expected a face with at least 3 vertices, found ", corners);
      face_lines.push_back(number);
      return;
    }
    for (const std::string_view what : {"the vertex x coordinate", "the vertex y coordinate", "the vertex z coordinate"})
      words.number(what);
  });
  return face_lines;
}

struct ObjState {
  std::string path;
  std::vector<int64_t> face_lines;  // line of each face, for messages
  MeshBuilder mesh;
  size_t faces_seen = 0;
  std::vector<int64_t> corners;
};

void on_vertex(void* user, double x, double y, double z, double) {
  ObjState& s = *static_cast<ObjState*>(user);
  s.mesh.xyz.insert(s.mesh.xyz.end(), {x, y, z});  // finiteness was checked by check_lines
}

void on_face(void* user, tinyobj::index_t* indices, int count) {
  ObjState& s = *static_cast<ObjState*>(user);
  QLOSS_CHECK(s.faces_seen < s.face_lines.size(), s.path, ": tinyobjloader found a face after line ",
              s.face_lines.empty() ? 0 : s.face_lines.back(), " that is not an 'f' line");
  const int64_t line = s.face_lines[s.faces_seen++];
  const auto fail_here = [&](const auto&... args) { fail(s.path, ":", line, ": ", args...); };
  const int64_t defined = s.mesh.vertex_count();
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
  const std::string bytes = read_file_bytes(path);
  ObjState state;
  state.path = path;
  state.face_lines = check_lines(bytes, path);
  MemoryBuffer buffer(bytes);
  std::istream in(&buffer);
  tinyobj::callback_t callbacks;
  callbacks.vertex_cb = on_vertex;
  callbacks.index_cb = on_face;
  std::string warn, err;
  if (!tinyobj::LoadObjWithCallback(in, callbacks, &state, nullptr, &warn, &err))
    fail(path, ": tinyobjloader failed: ", err);
  state.mesh.finish(V, F);
}

}  // namespace qloss
