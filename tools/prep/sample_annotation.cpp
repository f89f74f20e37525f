// sample_annotation.cpp: a sample's ABC features file, checked against its source and mapped
// into the sample's frame (see sample_annotation.h).
#include "tools/prep/sample_annotation.h"

#include <array>
#include <charconv>
#include <filesystem>
#include <set>
#include <vector>

#include "core/error.h"
#include "geometry/read_mesh.h"
#include "tools/prep/prep_pipeline.h"

namespace qloss {

namespace fs = std::filesystem;

std::string features_path(const std::string& source) {
  const fs::path src(source);
  const std::string stem = src.stem().string();
  std::vector<fs::path> candidates;
  if (const size_t t = stem.rfind("_trimesh_"); t != std::string::npos)
    candidates.push_back(src.parent_path() / (stem.substr(0, t) + "_features_" + stem.substr(t + 9) + ".yml"));
  candidates.push_back(src.parent_path() / (stem + ".yml"));
  for (const fs::path& p : candidates) {
    std::error_code ec;
    if (!source.empty() && fs::is_regular_file(p, ec)) return p.string();
  }
  return "";
}

namespace {

// The numbers of a metadata value ("x y z", or one number); empty when it is not `count` numbers.
std::vector<double> numbers(const Sample& s, const std::string& key, size_t count) {
  const auto it = s.metadata.find(key);
  if (it == s.metadata.end()) return {};
  std::vector<double> out;
  const char *p = it->second.data(), *end = p + it->second.size();
  while (p < end) {
    if (*p == ' ') {
      ++p;
      continue;
    }
    double x = 0;
    const auto r = std::from_chars(p, end, x);
    if (r.ec != std::errc()) return {};
    out.push_back(x);
    p = r.ptr;
  }
  return out.size() == count ? out : std::vector<double>{};
}

using Position = std::array<double, 3>;
Position position(const MatrixX3d& V, Eigen::Index v) { return {V(v, 0), V(v, 1), V(v, 2)}; }

// The rows of `segments` (raw indices into V) whose two ends are, by position, vertices of C.
MatrixX2i segments_of_component(const MatrixX2i& segments, const MatrixX3d& V, const MatrixX3d& C) {
  std::set<Position> in_component;
  for (Eigen::Index v = 0; v < C.rows(); ++v) in_component.insert(position(C, v));
  std::vector<Eigen::Index> keep;
  for (Eigen::Index s = 0; s < segments.rows(); ++s)
    if (in_component.count(position(V, segments(s, 0))) && in_component.count(position(V, segments(s, 1)))) keep.push_back(s);
  MatrixX2i out(Eigen::Index(keep.size()), 2);
  for (size_t k = 0; k < keep.size(); ++k) out.row(Eigen::Index(k)) = segments.row(keep[k]);
  return out;
}

}  // namespace

std::optional<SampleAnnotation> sample_annotation(const Sample& s, std::string& note) {
  note.clear();
  const auto source = s.metadata.find("source");
  const std::string file = source == s.metadata.end() ? "" : features_path(source->second);
  if (file.empty()) return std::nullopt;
  const std::vector<double> centre = numbers(s, "unit_sphere_centre", 3), scale = numbers(s, "unit_sphere_scale", 1),
                            component = numbers(s, "component", 1);
  if (centre.empty() || scale.empty() || component.empty() || !(scale[0] > 0.0) || component[0] < 0) {
    note = file + ": not used for " + s.name + ": the sample lacks a valid component, unit_sphere_centre or unit_sphere_scale";
    return std::nullopt;
  }
  MatrixX3d V;
  MatrixX3i F;
  MatrixX2i segments;
  try {
    segments = sharp_curve_segments(read_abc_features(file));
    read_mesh(source->second, V, F);
  } catch (const Error& e) {
    note = std::string(e.what()) + " (annotation not used for " + s.name + ")";
    return std::nullopt;
  }
  const std::string prefix = file + ": not used for " + s.name + ": ";
  if (segments.size() > 0 && segments.maxCoeff() >= V.rows()) {
    note = prefix + "it names vertex " + std::to_string(segments.maxCoeff()) + ", " + source->second + " has " +
           std::to_string(V.rows());
    return std::nullopt;
  }
  if (const Eigen::Index off = segments_off_mesh(segments, F); off > 0) {
    note = prefix + std::to_string(off) + " of its " + std::to_string(segments.rows()) + " sharp segments are not edges of " +
           source->second + " (it numbers another mesh's vertices)";
    return std::nullopt;
  }
  std::vector<MatrixX3d> Vs;
  std::vector<MatrixX3i> Fs;
  mesh_components(V, F, Vs, Fs);
  const size_t c = size_t(component[0]);
  auto recorded = [&](const char* key, Eigen::Index found) {
    const std::vector<double> n = numbers(s, key, 1);
    return n.empty() || n[0] == double(found);
  };
  if (c >= Vs.size() || !recorded("input_vertices", Vs[c].rows()) || !recorded("input_faces", Fs[c].rows())) {
    note = prefix + source->second + " split as qloss prep does has no component " + std::to_string(c) +
           " with the sample's input_vertices and input_faces (changed since prep?)";
    return std::nullopt;
  }
  const Eigen::RowVector3d t(centre[0], centre[1], centre[2]);
  return SampleAnnotation{file, sharp_curves_in_frame(V, segments_of_component(segments, V, Vs[c]), t, scale[0])};
}

}  // namespace qloss
