// test_sharp_abc.cpp: the sharp-edge detector against ABC's own sharp-feature annotations
// (../shared/data/abc, when present; skipped with a message otherwise).
//
// Each raw ABC mesh (read as it is: not cleaned, not simplified) comes with a features file whose
// curves list, in order, the OBJ vertices they pass through, and say whether the CAD model's
// curve is sharp. With the detector's defaults (30 degrees, boundary and non-manifold edges
// sharp) we measure:
//   edge recall    fraction of annotated sharp edges (consecutive vert_indices of a sharp curve
//                  that are an edge of the mesh) that the detector finds
//   vertex recall  fraction of vertices of sharp curves that lie on a detected sharp edge
//   precision      fraction of detected sharp edges whose two vertices both lie on sharp curves
// and assert lower bounds a little under the numbers measured (MESSAGE prints them with a
// breakdown; geometry/README.md tabulates them). 00007974_5.yml indexes the whole ABC model's
// vertices, not those of the component NH-Rep split off (checked: about 1% of its consecutive
// pairs are mesh edges), so NH-Rep's .fea of the same curves, renumbered, stands in; 00000006_0
// is measured with both. What the misses and extras are:
//   - annotated sharp edges under 30 degrees: ABC marks a curve sharp when the CAD surfaces meet
//     without tangent continuity, however shallow the angle (the missed edges' median dihedral
//     is 28 degrees on 00000049, 20 on 00000058, 14 on 00007974_5); an angle threshold cannot
//     see them. 00000006_0.fea lists 22 nearly flat edges (median 2 degrees) beyond its .yml.
//   - detected edges off the sharp curves: creases of the tessellation of curved surfaces
//     (facets 30 degrees or more apart; median 37-40 degrees on 00000058, 00000655, 00007974_5),
//     a few edges along smooth (sharp: false) curves, and on 00000049 creases that leave a sharp
//     curve (all 152 have one end on one; median 33 degrees; not inspected further).
#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "core/io/file_bytes.h"
#include "geometry/abc_features.h"
#include "geometry/read_mesh.h"
#include "geometry/sharp_edges.h"
#include "tests/test_util.h"

using namespace qloss;
using namespace qloss::test;

namespace {

struct Agreement {
  double edge_recall = 0, vertex_recall = 0, precision = 0;
  double pairs_on_mesh = 0;  // fraction of the annotation's consecutive pairs that are mesh edges
  size_t annotated = 0, detected = 0;
};

using Edge = std::pair<int, int>;
Edge edge(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

// What an annotation says about a mesh of #V vertices: the vertex pairs along sharp curves, and
// which vertices lie on sharp / smooth curves.
struct Annotation {
  std::vector<Edge> sharp_pairs;
  std::vector<char> on_sharp, on_smooth;
};

Annotation from_yml(const std::string& yml, Eigen::Index vertices) {
  Annotation a{{}, std::vector<char>(size_t(vertices), 0), std::vector<char>(size_t(vertices), 0)};
  for (const FeatureCurve& c : read_abc_features(yml)) {
    const bool in_range = std::all_of(c.vert_indices.begin(), c.vert_indices.end(), [&](int v) { return v < vertices; });
    REQUIRE(in_range);
    for (int v : c.vert_indices) (c.sharp ? a.on_sharp : a.on_smooth)[size_t(v)] = 1;
    if (c.sharp)
      for (size_t i = 0; i + 1 < c.vert_indices.size(); ++i)
        if (c.vert_indices[i] != c.vert_indices[i + 1]) a.sharp_pairs.push_back(edge(c.vert_indices[i], c.vert_indices[i + 1]));
  }
  return a;
}

// NH-Rep's .fea: a count, then one sharp edge per line as two vertex indices.
Annotation from_fea(const std::string& fea, Eigen::Index vertices) {
  Annotation a{{}, std::vector<char>(size_t(vertices), 0), std::vector<char>(size_t(vertices), 0)};
  std::istringstream in(read_file_bytes(fea));
  size_t count = 0;
  REQUIRE(bool(in >> count));
  for (int u, v; in >> u >> v;) {
    REQUIRE((u >= 0 && v >= 0 && u < vertices && v < vertices));
    a.sharp_pairs.push_back(edge(u, v));
    a.on_sharp[size_t(u)] = a.on_sharp[size_t(v)] = 1;
  }
  CHECK(a.sharp_pairs.size() == count);
  return a;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

Agreement agreement(const std::string& name, const MatrixX3d& V, const MatrixX3i& F, const Annotation& note) {
  std::set<Edge> mesh_edges;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) mesh_edges.insert(edge(F(f, k), F(f, (k + 1) % 3)));
  std::set<Edge> annotated;
  for (const Edge& e : note.sharp_pairs)
    if (mesh_edges.count(e)) annotated.insert(e);
  const SharpEdges s = sharp_edges(V, F);
  // Every edge's dihedral angle, for the breakdown of the misses.
  const SharpEdges all = sharp_edges(V, F, {.angle_deg = 1e-300});  // every edge not exactly flat
  std::map<Edge, double> angle;
  for (Eigen::Index e = 0; e < all.E.rows(); ++e) angle[edge(all.E(e, 0), all.E(e, 1))] = all.angle_deg(e);
  std::set<Edge> detected;
  std::vector<char> on_detected(size_t(V.rows()), 0);
  for (Eigen::Index e = 0; e < s.E.rows(); ++e) {
    detected.insert(edge(s.E(e, 0), s.E(e, 1)));
    on_detected[size_t(s.E(e, 0))] = on_detected[size_t(s.E(e, 1))] = 1;
  }
  size_t found = 0;
  std::vector<double> missed_angles;  // all under 30 degrees (or faces of zero area): the detector's rule
  for (const Edge& e : annotated) {
    found += detected.count(e);
    if (!detected.count(e)) missed_angles.push_back(angle.count(e) ? angle[e] : 0.0);
  }
  size_t sharp_vertices = 0, sharp_found = 0;
  for (size_t v = 0; v < note.on_sharp.size(); ++v) {
    sharp_vertices += note.on_sharp[v];
    sharp_found += note.on_sharp[v] && on_detected[v];
  }
  size_t both = 0, open = 0, on_smooth = 0, touching = 0;
  std::vector<double> extra_angles;
  for (Eigen::Index e = 0; e < s.E.rows(); ++e) {
    const size_t u = size_t(s.E(e, 0)), v = size_t(s.E(e, 1));
    if (note.on_sharp[u] && note.on_sharp[v]) {
      ++both;
      continue;
    }
    open += s.faces(e) != 2;
    if (s.faces(e) == 2) extra_angles.push_back(s.angle_deg(e));
    on_smooth += (note.on_sharp[u] || note.on_smooth[u]) && (note.on_sharp[v] || note.on_smooth[v]);
    touching += note.on_sharp[u] || note.on_sharp[v];
  }
  Agreement a;
  a.annotated = annotated.size();
  a.detected = detected.size();
  a.pairs_on_mesh = note.sharp_pairs.empty() ? 0.0 : double(annotated.size()) / double(std::set<Edge>(
                                                        note.sharp_pairs.begin(), note.sharp_pairs.end()).size());
  a.edge_recall = annotated.empty() ? 0.0 : double(found) / double(annotated.size());
  a.vertex_recall = sharp_vertices == 0 ? 0.0 : double(sharp_found) / double(sharp_vertices);
  a.precision = detected.empty() ? 0.0 : double(both) / double(detected.size());
  MESSAGE(name, ": ", V.rows(), " vertices; ", a.annotated, " annotated sharp edges (", a.pairs_on_mesh,
          " of the annotated pairs are mesh edges), ", a.detected, " detected. Edge recall ", a.edge_recall, " (",
          annotated.size() - found, " missed, median dihedral ", median(missed_angles), " degrees), vertex recall ",
          a.vertex_recall, ", precision ", a.precision, " (", detected.size() - both, " off the sharp curves: ", open,
          " boundary or non-manifold, ", on_smooth, " along smooth curves, ", touching,
          " touching a sharp curve; median dihedral ", median(extra_angles), " degrees)");
  return a;
}

}  // namespace

TEST_CASE("sharp edges: the detector agrees with ABC's sharp-curve annotations") {
  struct Pair {
    std::string obj, annotation;                   // a features .yml, or NH-Rep's .fea
    double edge_recall, vertex_recall, precision;  // lower bounds, a little under the numbers measured
  };
  const std::vector<Pair> pairs = {
      {"yunfan1202__NEF_code/00000952_876193514da845ec90d9c64f_trimesh_000.obj",
       "yunfan1202__NEF_code/00000952_876193514da845ec90d9c64f_features_000.yml", 0.99, 0.99, 0.99},
      {"ldXiao__PatchEmbed/00000049_aa208c45e8734584a147f595_trimesh_000.obj",
       "ldXiao__PatchEmbed/00000049_aa208c45e8734584a147f595_features_000.yml", 0.9, 0.93, 0.93},
      {"ldXiao__PatchEmbed/00000058_666139e3bff64d4e8a6ce183_trimesh_007.obj",
       "ldXiao__PatchEmbed/00000058_666139e3bff64d4e8a6ce183_features_007.yml", 0.8, 0.8, 0.8},
      {"ldXiao__PatchEmbed/00000655_d87d11d9c3ca4ee5a88797ae_trimesh_003.obj",
       "ldXiao__PatchEmbed/00000655_d87d11d9c3ca4ee5a88797ae_features_003.yml", 0.99, 0.99, 0.6},
      {"guohaoxiang__NH-Rep/00000006_0.obj", "guohaoxiang__NH-Rep/00000006_0.yml", 0.99, 0.99, 0.99},
      {"guohaoxiang__NH-Rep/00000006_0.obj", "guohaoxiang__NH-Rep/00000006_0.fea", 0.97, 0.97, 0.99},
      // 00007974_5.yml indexes the whole ABC model's vertices, not this component's (NH-Rep split
      // it off and renumbered; checked below), so its .fea, the same curves renumbered, stands in.
      {"guohaoxiang__NH-Rep/00007974_5.obj", "guohaoxiang__NH-Rep/00007974_5.fea", 0.9, 0.9, 0.6},
  };
  if (shared_path("data/abc").empty()) return skip("../shared/data/abc not found (set QLOSS_SHARED)");
  for (const Pair& p : pairs) {
    const std::string obj = shared_path("data/abc/" + p.obj), note = shared_path("data/abc/" + p.annotation);
    if (obj.empty() || note.empty()) {
      MESSAGE("skipped: ../shared/data/abc/", p.obj, " or ", p.annotation, " not found");
      continue;
    }
    MatrixX3d V;
    MatrixX3i F;
    read_mesh(obj, V, F);
    const bool fea = note.ends_with(".fea");
    const Agreement a = agreement(p.annotation, V, F, fea ? from_fea(note, V.rows()) : from_yml(note, V.rows()));
    CHECK(a.pairs_on_mesh >= (fea ? 0.99 : 1.0));  // a few .fea pairs are not edges of the mesh
    CHECK(a.edge_recall >= p.edge_recall);
    CHECK(a.vertex_recall >= p.vertex_recall);
    CHECK(a.precision >= p.precision);
  }
  const std::string obj = shared_path("data/abc/guohaoxiang__NH-Rep/00007974_5.obj");
  const std::string yml = shared_path("data/abc/guohaoxiang__NH-Rep/00007974_5.yml");
  if (!obj.empty() && !yml.empty()) {
    MatrixX3d V;
    MatrixX3i F;
    read_mesh(obj, V, F);
    CHECK(agreement("00007974_5.yml (not this mesh's numbering)", V, F, from_yml(yml, V.rows())).pairs_on_mesh < 0.05);
  }
}
