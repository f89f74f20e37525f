// test_sharp_features.cpp: the ABC features reader (geometry/abc_features.h) on both YAML styles,
// on YAML it must refuse (with the file and line, never a crash), the sharp segments it gives,
// their mapping into a sample's frame, and the real annotation files of ../shared/data/abc
// (skipped, visibly, without them).
#include <doctest/doctest.h>

#include <set>
#include <string>
#include <utility>

#include "core/error.h"
#include "geometry/abc_features.h"
#include "geometry/read_mesh.h"
#include "geometry/sharp_edges.h"
#include "mesh_fixtures.h"
#include "tests/test_util.h"

using namespace qloss;
using namespace qloss::test;

namespace {

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

// The message parse_abc_features throws for text, or "" when it does not throw.
std::string error_of(const std::string& text) {
  try {
    parse_abc_features(text, "bad.yml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("ABC features reader: block and flow YAML give the same curves, wrapped lists read whole") {
  const std::string block =
      "# an ABC features file\n"
      "curves:\n"
      "- direction: [0.5, -0.86, 0.0]\n"
      "  sharp: true\n"
      "  type: Line\n"
      "  vert_indices: [0, 12, 13,\n"
      "    14, 1]\n"
      "  vert_parameters: [0.1, 0.2,\n"
      "    0.3]\n"
      "  poles:\n"
      "  - [1.0, 2.0, 3.0]\n"
      "  - [4.0, 5.0, 6.0]\n"
      "- sharp: false\n"
      "  type: 'Circle'\n"
      "  vert_indices:\n"
      "  - 3\n"
      "  - 4\n"
      "surfaces:\n"
      "- face_indices: [0, 1]\n"
      "  vert_indices: [7, 8]\n";
  const std::string flow =
      "{curves: [{direction: [0.5, -0.86, 0.0], sharp: true, type: Line, vert_indices: [0, 12, 13,\n"
      "        14, 1], poles: [[1.0, 2.0, 3.0], [4.0, 5.0,\n 6.0]]}, {sharp: false, type: \"Circle\",\n"
      "      vert_indices: [3, 4]}], surfaces: [{face_indices: [0, 1], vert_indices: [7, 8]}]}\n";
  for (const std::string& text : {block, flow}) {
    const std::vector<FeatureCurve> c = parse_abc_features(text, "x.yml");
    REQUIRE(c.size() == 2);  // the surfaces' vert_indices are not curves
    CHECK(c[0].sharp);
    CHECK(c[0].vert_indices == std::vector<int>{0, 12, 13, 14, 1});
    CHECK_FALSE(c[1].sharp);
    CHECK(c[1].vert_indices == std::vector<int>{3, 4});
  }
  CHECK(parse_abc_features(block, "x.yml")[0].line == 3);
  CHECK(parse_abc_features(block, "x.yml")[1].line == 13);
  CHECK(parse_abc_features(flow, "x.yml")[1].line == 3);
}

TEST_CASE("ABC features reader: other YAML is an error naming the file and line, never a crash") {
  const std::vector<std::string> hostile = {
      "",
      "curves: 5\n",
      "curves: [\n",
      "{curves: [{sharp: true, vert_indices: [1, 2}\n",
      "curves:\n\t- sharp: true\n",
      "curves:\n- sharp: maybe\n",
      "curves:\n- vert_indices: [1, -2]\n",
      "curves:\n- vert_indices: [1, 2.5]\n",
      "curves:\n- vert_indices: 3\n",
      "curves:\n- description: |\n    text\n",
      "curves:\n- 'unterminated\n",
      "curves:\n  - a\n - b\n",
      "- a\n- b\n",
      std::string(100000, '['),
      repeat("- ", 300) + "x\n",
      repeat("curves:\n  ", 300),
      "a: b: c\n",
      "curves:\n- sharp: true\n   vert_indices: [1]\n",
      std::string("\xff\xfe\x00\x01", 4),
  };
  for (const std::string& text : hostile) {
    INFO(text.substr(0, 40));
    CHECK(error_of(text).rfind("bad.yml:", 0) == 0);
  }
  // The line is the offending value's, in both styles.
  CHECK(error_of("curves:\n- sharp: true\n  vert_indices: [0, 1]\n- sharp: true\n  vert_indices: [2,\n    x, 4]\n") ==
        "bad.yml:6: expected a vertex index (an integer >= 0), found 'x'");
  CHECK(error_of("{curves: [{sharp: true},\n  {sharp: yes}]}\n") == "bad.yml:2: expected sharp: true or false, found 'yes'");
  CHECK(error_of("curves:\n- sharp: true\n  vert_indices: [0, 1\n") == "bad.yml:4: expected ']' before the end of the file");
  // What it does read of harmless extras: comments, document markers, quoted keys.
  const auto c = parse_abc_features("---\ncurves: # the list\n- \"sharp\": true  # yes\n  vert_indices: []\n...\n", "ok.yml");
  REQUIRE(c.size() == 1);
  CHECK(c[0].sharp);
  CHECK(c[0].vert_indices.empty());
  CHECK_THROWS_WITH_AS(read_abc_features("/nonexistent/x_features_000.yml"), doctest::Contains("/nonexistent/x_features_000.yml"),
                       Error);
}

TEST_CASE("ABC features: sharp segments are the sharp curves' consecutive pairs, once each, sharp: false skipped") {
  const std::vector<FeatureCurve> curves = parse_abc_features(
      "curves:\n"
      "- sharp: true\n  vert_indices: [5, 2, 2, 7]\n"      // a repeated index makes no segment
      "- sharp: false\n  vert_indices: [0, 1, 3]\n"        // smooth: none
      "- sharp: true\n  vert_indices: [7, 2, 9]\n"         // 7-2 again, reversed: once
      "- sharp: true\n  vert_indices: [4]\n"               // one vertex: no segment
      "- vert_indices: [8, 6]\n",                          // no sharp key: smooth
      "x.yml");
  MatrixX2i expected(3, 2);
  expected << 2, 5, 2, 7, 2, 9;  // lower index first, rows ascending
  const MatrixX2i E = sharp_curve_segments(curves);
  CHECK(E == expected);
  // Against a mesh: the unit cube's sides (12 edges, 6 face diagonals); 0-7 crosses the cube.
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  MatrixX2i on(3, 2), off(3, 2);
  on << 0, 1, 1, 3, 1, 2;  // two edges and a diagonal: all sides of faces
  off << 0, 1, 0, 7, 4, 3;
  CHECK(segments_off_mesh(on, F) == 0);
  CHECK(segments_off_mesh(off, F) == 2);
}

TEST_CASE("ABC features: the curves in the sample's frame are (raw - centre) / scale, sampled as the detector samples") {
  MatrixX3d raw;
  MatrixX3i F;
  unit_cube(raw, F);
  raw = raw * 40.0;
  raw.rowwise() += Eigen::RowVector3d(100, -20, 5);
  MatrixX2i segments(3, 2);
  segments << 0, 1, 1, 3, 5, 7;  // vertices 0 1 3 5 7; 2, 4 and 6 are on no segment
  const Eigen::RowVector3d centre(120, 0, 25);
  const double scale = 34.64;
  const SharpCurves c = sharp_curves_in_frame(raw, segments, centre, scale);
  REQUIRE(c.V.rows() == 5);
  CHECK(c.raw == (Eigen::VectorXi(5) << 0, 1, 3, 5, 7).finished());
  for (Eigen::Index a = 0; a < 5; ++a) CHECK((c.V.row(a) * scale + centre - raw.row(c.raw(a))).norm() < 1e-12);
  REQUIRE(c.E.rows() == 3);
  for (Eigen::Index s = 0; s < 3; ++s) {
    CHECK(c.raw(c.E(s, 0)) == segments(s, 0));
    CHECK(c.raw(c.E(s, 1)) == segments(s, 1));
  }
  // Sampled with edge_samples, each segment (length 40 / 34.64) gets what a detected edge of that
  // length gets from sharp_edge_samples: here the cube's own 12 edges, mapped the same way.
  const SharpEdges all = sharp_edges(raw, F);
  const SharpSamples detected = sharp_edge_samples((raw.rowwise() - centre) / scale, all, 0.1);
  const SharpSamples annotated = edge_samples(c.V, c.E, 0.1);
  CHECK(annotated.points.rows() == 3 * detected.points.rows() / 12);
  CHECK(annotated.corners.rows() == 0);
  CHECK_THROWS_AS(sharp_curves_in_frame(raw, segments, centre, 0.0), Error);
  segments(2, 1) = 8;
  CHECK_THROWS_AS(sharp_curves_in_frame(raw, segments, centre, scale), Error);
}

TEST_CASE("ABC features: the real annotation files of ../shared/data/abc are edges of their meshes") {
  struct Annotated {
    std::string obj, yml;
    Eigen::Index segments;  // sharp segments on the mesh, as geometry/README.md's table counts them
    bool fits;              // false: the file numbers another mesh's vertices
  };
  const std::vector<Annotated> files = {
      {"yunfan1202__NEF_code/00000952_876193514da845ec90d9c64f_trimesh_000.obj",
       "yunfan1202__NEF_code/00000952_876193514da845ec90d9c64f_features_000.yml", 690, true},
      {"ldXiao__PatchEmbed/00000049_aa208c45e8734584a147f595_trimesh_000.obj",
       "ldXiao__PatchEmbed/00000049_aa208c45e8734584a147f595_features_000.yml", 3074, true},
      {"ldXiao__PatchEmbed/00000058_666139e3bff64d4e8a6ce183_trimesh_007.obj",
       "ldXiao__PatchEmbed/00000058_666139e3bff64d4e8a6ce183_features_007.yml", 799, true},
      {"ldXiao__PatchEmbed/00000655_d87d11d9c3ca4ee5a88797ae_trimesh_003.obj",
       "ldXiao__PatchEmbed/00000655_d87d11d9c3ca4ee5a88797ae_features_003.yml", 87, true},
      {"guohaoxiang__NH-Rep/00000006_0.obj", "guohaoxiang__NH-Rep/00000006_0.yml", 982, true},  // flow style
      {"guohaoxiang__NH-Rep/00007974_5.obj", "guohaoxiang__NH-Rep/00007974_5.yml", 0, false},
  };
  if (shared_path("data/abc").empty()) return skip("../shared/data/abc not found (set QLOSS_SHARED)");
  for (const Annotated& f : files) {
    const std::string obj = shared_path("data/abc/" + f.obj), yml = shared_path("data/abc/" + f.yml);
    if (obj.empty() || yml.empty()) {
      MESSAGE("skipped: ../shared/data/abc/", f.yml, " or its mesh not found");
      continue;
    }
    INFO(f.yml);
    MatrixX3d V;
    MatrixX3i F;
    read_mesh(obj, V, F);
    const std::vector<FeatureCurve> curves = read_abc_features(yml);
    const MatrixX2i E = sharp_curve_segments(curves);
    REQUIRE(E.rows() > 0);
    CHECK(E.maxCoeff() < V.rows());
    const Eigen::Index off = segments_off_mesh(E, F);
    MESSAGE(f.yml, ": ", curves.size(), " curves, ", E.rows(), " sharp segments, ", off, " not edges of the mesh");
    if (f.fits) {
      CHECK(off == 0);
      CHECK(E.rows() == f.segments);
    } else {
      CHECK(off > E.rows() * 9 / 10);
    }
  }
}
