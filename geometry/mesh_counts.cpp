// mesh_counts.cpp: header counts, or counted lines (see mesh_counts.h).
#include "geometry/mesh_counts.h"

#include <algorithm>
#include <climits>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "geometry/ply_header.h"
#include "geometry/read_mesh.h"
#include "geometry/read_stl.h"
#include "geometry/text_cursor.h"

namespace qloss {
namespace {

// The first `limit` bytes of the file (fewer when it is shorter).
std::string file_head(const std::string& path, size_t limit) {
  std::ifstream in(path, std::ios::binary);
  QLOSS_CHECK(in.good(), path, ": cannot open the mesh file");
  std::string head(limit, '\0');
  in.read(head.data(), std::streamsize(limit));
  head.resize(size_t(in.gcount()));
  return head;
}

// Calls visit(line) for each line of the file (ended by \n or \r), read 1 MiB at a time, with
// leading blanks removed.
template <class Visit>
void for_each_file_line(const std::string& path, Visit&& visit) {
  std::ifstream in(path, std::ios::binary);
  QLOSS_CHECK(in.good(), path, ": cannot open the mesh file");
  std::string chunk(1 << 20, '\0'), carry;  // carry: the unfinished last line of the previous chunk
  while (in) {
    in.read(chunk.data(), std::streamsize(chunk.size()));
    const std::string_view got(chunk.data(), size_t(in.gcount()));
    size_t start = 0;
    for (size_t i = 0; i < got.size(); ++i) {
      if (got[i] != '\n' && got[i] != '\r') continue;
      std::string_view line = got.substr(start, i - start);
      if (!carry.empty()) line = (carry += line);
      line.remove_prefix(std::min(line.find_first_not_of(" \t"), line.size()));
      visit(line);
      carry.clear();
      start = i + 1;
    }
    carry += got.substr(start);
  }
  std::string_view line = carry;
  line.remove_prefix(std::min(line.find_first_not_of(" \t"), line.size()));
  visit(line);
}

bool starts_word(std::string_view line, std::string_view word) {
  if (line.size() < word.size()) return false;
  for (size_t i = 0; i < word.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(line[i])) != word[i]) return false;
  return line.size() == word.size() || line[word.size()] == ' ' || line[word.size()] == '\t';
}

void count_obj(const std::string& path, MeshCounts& c) {
  for_each_file_line(path, [&](std::string_view line) {
    if (starts_word(line, "v")) {
      ++c.vertices;
    } else if (starts_word(line, "f")) {
      TextCursor words{line.substr(1), path};
      uint64_t corners = 0;
      while (!words.token().empty()) ++corners;
      c.triangles += corners > 2 ? corners - 2 : 0;
    }
  });
}

void count_stl(const std::string& path, MeshCounts& c) {
  const std::string head = file_head(path, 84);
  if (stl_is_ascii(head, c.file_bytes)) {
    for_each_file_line(path, [&](std::string_view line) { c.triangles += starts_word(line, "facet"); });
  } else if (head.size() == 84) {
    c.triangles = uint64_t(uint8_t(head[80])) | uint64_t(uint8_t(head[81])) << 8 | uint64_t(uint8_t(head[82])) << 16 |
                  uint64_t(uint8_t(head[83])) << 24;
  }
  c.vertices = 3 * c.triangles;
}

void count_ply(const std::string& path, MeshCounts& c) {
  try {
    const PlyHeader h = read_ply_header(file_head(path, 1 << 16), path, c.file_bytes);
    for (const PlyElement& e : h.elements) {
      if (e.name == "vertex") c.vertices = uint64_t(e.count);
      if (e.name == "face") c.triangles = uint64_t(e.count);
    }
  } catch (const Error&) {  // the reader names the problem
  }
}

void count_off(const std::string& path, MeshCounts& c) {
  const std::string head = file_head(path, 1 << 16);
  TextCursor in{head, path, '#'};
  try {
    in.token();  // the keyword
    c.vertices = uint64_t(in.integer("the vertex count", 0, INT_MAX));
    c.triangles = uint64_t(in.integer("the face count", 0, INT_MAX));
  } catch (const Error&) {  // the reader names the problem
    c.vertices = c.triangles = 0;
  }
}

}  // namespace

MeshCounts mesh_counts(const std::string& path) {
  MeshCounts c;
  std::error_code ec;
  c.file_bytes = std::filesystem::file_size(path, ec);
  QLOSS_CHECK(!ec, path, ": cannot read the mesh file's size: ", ec.message());
  const std::string ext = mesh_extension(path);
  if (ext == ".obj") count_obj(path, c);
  else if (ext == ".stl") count_stl(path, c);
  else if (ext == ".ply") count_ply(path, c);
  else if (ext == ".off") count_off(path, c);
  else fail(path, ": unknown mesh file extension '", ext, "': expected .obj, .ply, .off or .stl");
  return c;
}

}  // namespace qloss
