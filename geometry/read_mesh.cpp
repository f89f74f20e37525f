// read_mesh.cpp: dispatch on the file extension (see read_mesh.h).
#include "geometry/read_mesh.h"

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "geometry/read_obj.h"
#include "geometry/read_off.h"
#include "geometry/read_ply.h"
#include "geometry/read_stl.h"

namespace qloss {

std::string mesh_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

void read_mesh(const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  const std::string ext = mesh_extension(path);
  if (ext == ".obj") return read_obj(path, V, F);
  if (ext == ".ply") return read_ply(path, V, F);
  if (ext == ".off") return read_off(path, V, F);
  if (ext == ".stl") return read_stl(path, V, F);
  fail(path, ": unknown mesh file extension '", ext, "': expected .obj, .ply, .off or .stl");
}

}  // namespace qloss
