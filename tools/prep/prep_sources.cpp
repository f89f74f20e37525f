// prep_sources.cpp: what `qloss prep` reads — mesh files found on the command line and in
// folders, or generated parts (see prep_pipeline.h).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>

#include "geometry/read_mesh.h"
#include "tools/prep/prep_pipeline.h"
#include "tools/prep/prep_split.h"

namespace qloss {

namespace fs = std::filesystem;

static bool is_mesh_file(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".obj" || ext == ".ply" || ext == ".off" || ext == ".stl";
}

// Adds the mesh files under folder to files (path -> named on the command line); returns how many
// were found, or notes in problems why the search stopped.
static size_t add_folder(const std::string& folder, std::map<std::string, bool>& files,
                         std::vector<std::string>& problems) {
  size_t found = 0;
  std::error_code ec;
  fs::recursive_directory_iterator it(folder, fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec) || !is_mesh_file(it->path())) continue;
    files.emplace(it->path().lexically_normal().string(), false);
    ++found;
  }
  if (ec) problems.push_back(folder + ": the search of this folder stopped early: " + ec.message());
  return found;
}

std::vector<PrepSource> mesh_sources(const std::vector<std::string>& inputs, std::vector<std::string>& problems) {
  std::map<std::string, bool> files;  // sorted by path, each once; true when named itself
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (!fs::is_directory(input, ec)) {
      files[fs::path(input).lexically_normal().string()] = true;  // a missing file fails when read
    } else if (add_folder(input, files, problems) == 0) {
      problems.push_back(input + ": no .obj, .ply, .off or .stl files in this folder or below it");
    }
  }
  std::map<std::string, int> stem_count;
  for (const auto& [path, named] : files) ++stem_count[sanitize_name(fs::path(path).stem().string())];
  std::vector<PrepSource> sources;
  for (const auto& [path, named] : files) {
    PrepSource s;
    s.source = path;
    s.stem = sanitize_name(fs::path(path).stem().string());
    if (stem_count[s.stem] > 1) {  // a.obj and a.stl, or dir1/a.obj and dir2/a.obj
      char hex[17];
      std::snprintf(hex, sizeof hex, "%08llx", (unsigned long long)(fnv1a64(path) & 0xffffffffull));
      s.stem += std::string("_") + hex;
    }
    s.named = named;
    std::error_code ec;
    const uintmax_t bytes = fs::file_size(path, ec);
    s.cost = ec ? 0 : uint64_t(bytes);
    s.load = [path = path](MatrixX3d& V, MatrixX3i& F) { read_mesh(path, V, F); };  // clang 14 cannot capture a binding
    s.need = [path = path] { return prep_memory_need(path); };
    sources.push_back(std::move(s));
  }
  return sources;
}

std::vector<PrepSource> synthetic_sources(const std::vector<PartRecipe>& recipes) {
  std::vector<PrepSource> sources;
  for (const PartRecipe& recipe : recipes) {
    PrepSource s;
    s.source = part_recipe_line(recipe);
    s.stem = sanitize_name(recipe.kind + "_" + std::to_string(recipe.seed));
    s.cost = uint64_t(recipe.vertices);
    s.load = [recipe](MatrixX3d& V, MatrixX3i& F) { make_part(recipe, V, F); };
    sources.push_back(std::move(s));
  }
  return sources;
}

}  // namespace qloss
