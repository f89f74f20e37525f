// test_annotated_eval.cpp: qloss eval against ABC's sharp-curve annotations — the features file
// found beside a sample's source (tools/prep/sample_annotation.h), its segments kept per component
// and mapped into the sample's frame, the metrics of evaluate_shape against it, and `qloss eval
// --split all --annotated` filling eval.csv's annotation columns (empty cells elsewhere) and
// eval.md's section; then a real ABC mesh of ../shared/data/abc (skipped, visibly, without it).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/file_bytes.h"
#include "geometry/aabb_tree.h"
#include "geometry/read_mesh.h"
#include "geometry/write_obj.h"
#include "tests/geometry/mesh_fixtures.h"
#include "tests/test_util.h"
#include "tests/tools/tiny_dataset.h"
#include "tools/commands.h"
#include "tools/prep/prep_pipeline.h"
#include "tools/prep/sample_annotation.h"
#include "tools/train/evaluate.h"

namespace qloss::test {

namespace fs = std::filesystem;

namespace {

// Two unit cubes (two_copies): 16 vertices, 24 faces, two components.
void two_cubes(MatrixX3d& V, MatrixX3i& F) {
  MatrixX3d C;
  MatrixX3i G;
  unit_cube(C, G);
  two_copies(C, G, V, F);
}

// The first cube's bottom face boundary (4 edges) is sharp, one of its top edges smooth; the
// second cube has 3 sharp edges. 0-7 (in the "bad" file) crosses the cube: no mesh edge.
const char* kFeatures =
    "curves:\n"
    "- sharp: true\n  type: Line\n  vert_indices: [0, 1, 3,\n    2, 0]\n"
    "- sharp: false\n  vert_indices: [4, 5]\n"
    "- sharp: true\n  vert_indices: [8, 9, 11]\n"
    "- sharp: true\n  vert_indices: [12, 13]\n"
    "surfaces:\n- vert_indices: [0, 1, 2, 3]\n";
const char* kBadFeatures = "curves:\n- sharp: true\n  vert_indices: [0, 7]\n";

// Writes DIR/STEM_trimesh_000.obj and its features file, and prepares each component as qloss
// prep does (resampled to 18 vertices, the tiny dataset's count) into the dataset `data`'s train
// split. Returns the samples.
std::vector<Sample> add_annotated_source(const std::string& data, const std::string& stem, const MatrixX3d& V,
                                         const MatrixX3i& F, const std::string& features) {
  const std::string obj = data + "/raw/" + stem + "_trimesh_000.obj";
  fs::create_directories(data + "/raw");
  write_obj(obj, V, F);
  std::ofstream(data + "/raw/" + stem + "_features_000.yml") << features;
  std::vector<MatrixX3d> Vs;
  std::vector<MatrixX3i> Fs;
  mesh_components(V, F, Vs, Fs);
  PrepOptions o;
  o.vertices = 18;
  o.metro_samples = 50;
  std::vector<Sample> out;
  std::ofstream train(data + "/train.txt", std::ios::app);
  for (size_t c = 0; c < Vs.size(); ++c) {
    double hausdorff = 0;
    const std::string name = stem + "_trimesh_000_c" + std::to_string(c);
    out.push_back(component_sample(Vs[c], Fs[c], obj, int(c), name, o, hausdorff));
    save_sample(sample_path(data, name), out.back());
    train << name << "\n";
  }
  return out;
}

int run_eval(const std::vector<std::string>& words) {
  std::vector<std::string> all = {"qloss", "eval"};
  all.insert(all.end(), words.begin(), words.end());
  std::vector<char*> argv;
  for (std::string& w : all) argv.push_back(w.data());
  return kEvalCommand.run(int(argv.size()), argv.data());
}

// eval.csv as shape name -> column name -> cell.
std::map<std::string, std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::istringstream in(read_file_bytes(path));
  std::string line;
  auto cells = [](const std::string& l) {
    std::vector<std::string> out(1);
    for (char ch : l) {
      if (ch == ',') {
        out.emplace_back();
      } else {
        out.back().push_back(ch);
      }
    }
    return out;
  };
  std::getline(in, line);
  const std::vector<std::string> header = cells(line);
  std::map<std::string, std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> c = cells(line);
    REQUIRE(c.size() == header.size());
    for (size_t k = 0; k < c.size(); ++k) rows[c[0]][header[k]] = c[k];
  }
  return rows;
}

}  // namespace

TEST_CASE("sample annotation: the features file beside the source, by ABC's name or the same stem") {
  const std::string dir = temp_dir("features_path");
  std::ofstream(dir + "/a_features_003.yml") << "curves: []\n";
  std::ofstream(dir + "/b.yml") << "curves: []\n";
  CHECK(features_path(dir + "/a_trimesh_003.obj") == dir + "/a_features_003.yml");
  CHECK(features_path(dir + "/b.obj") == dir + "/b.yml");
  CHECK(features_path(dir + "/a_trimesh_004.obj") == "");
  CHECK(features_path(dir + "/c.stl") == "");
  CHECK(features_path("kind=flange seed=1") == "");  // a generated part's source
  CHECK(features_path("") == "");
}

TEST_CASE("sample annotation: each component gets its own segments, in its own frame, and a file that does not fit is noted") {
  const std::string data = tiny_dataset("annotation_parts");
  MatrixX3d V;
  MatrixX3i F;
  two_cubes(V, F);
  const std::vector<Sample> parts = add_annotated_source(data, "part", V, F, kFeatures);
  REQUIRE(parts.size() == 2);
  std::string note;
  for (size_t c = 0; c < 2; ++c) {
    const std::optional<SampleAnnotation> a = sample_annotation(parts[c], note);
    REQUIRE(a);
    CHECK(note == "");
    CHECK(a->file == data + "/raw/part_features_000.yml");
    CHECK(a->curves.E.rows() == (c == 0 ? 4 : 3));
    // Each annotated vertex is a cube corner, which the sample keeps (refinement adds midpoints):
    // mapped into the frame it must land on a vertex of the sample.
    for (Eigen::Index i = 0; i < a->curves.V.rows(); ++i) {
      const double d = (parts[c].V.rowwise() - a->curves.V.row(i)).rowwise().norm().minCoeff();
      CHECK(d < 1e-12);
    }
  }
  const Sample bad = add_annotated_source(data, "bad", V.topRows(8), F.topRows(12), kBadFeatures)[0];
  CHECK_FALSE(sample_annotation(bad, note));
  CHECK(note.find(data + "/raw/bad_features_000.yml: not used for bad_trimesh_000_c0: 1 of its 1 sharp segments are not edges of") == 0);
  Sample moved = parts[1];
  moved.metadata["input_vertices"] = "9";  // the source changed since prep: its component 1 does not match
  CHECK_FALSE(sample_annotation(moved, note));
  CHECK(note.find("has no component 1 with the sample's input_vertices") != std::string::npos);
  Sample unparsed = parts[0];
  std::ofstream(data + "/raw/part_features_000.yml") << "curves:\n- sharp: perhaps\n";
  CHECK_FALSE(sample_annotation(unparsed, note));
  CHECK(note.find(data + "/raw/part_features_000.yml:2: expected sharp: true or false") == 0);
  CHECK_FALSE(sample_annotation(load_sample(sample_path(data, "shape0")), note));  // no source at all
  CHECK(note == "");
}

TEST_CASE("evaluate_shape: recall against the annotation, and the detector's agreement with it") {
  Sample cube{"cube", {}, {}, {}};
  unit_cube(cube.V, cube.F);
  const double spacing = 0.005 * bounding_box_diagonal(cube.V);
  const SharpEdges sharp = sharp_edges(cube.V, cube.F);
  SharpCurves all{cube.V, Eigen::VectorXi::LinSpaced(8, 0, 7), sharp.E};  // the detected edges themselves
  SharpCurves bottom = all;                                               // the 4 edges of the face z = 0
  bottom.E.resize(4, 2);
  bottom.E << 0, 1, 1, 3, 2, 3, 0, 2;
  Reconstruction r;
  r.points = edge_samples(cube.V, bottom.E, spacing).points;  // only the bottom face's edges reached
  const ShapeMetrics m = evaluate_shape(cube, r, EvalOptions{}, &bottom);
  CHECK(m.annotated);
  CHECK(m.annotated_segments == 4);
  CHECK(m.annotated_recall_1pct == 1.0);
  CHECK(m.annotated_recall_2pct == 1.0);
  CHECK(m.annotated_distance_mean == 0.0);
  CHECK(m.edge_recall_1pct < 0.5);        // the detector's 12 edges are reached only near the bottom
  CHECK(m.annotated_near_detector_1pct == 1.0);  // every annotated edge is detected
  CHECK(m.detector_near_annotated_1pct > 1.0 / 3.0);  // 4 of 12 detected edges, and their ends near the bottom
  CHECK(m.detector_near_annotated_1pct < 0.45);
  CHECK(m.detector_near_annotated_1pct == doctest::Approx(m.edge_recall_1pct));  // here the same question
  const ShapeMetrics whole = evaluate_shape(cube, r, EvalOptions{}, &all);
  CHECK(whole.annotated_recall_1pct == doctest::Approx(m.edge_recall_1pct));
  CHECK(whole.detector_near_annotated_1pct == 1.0);
  CHECK_FALSE(evaluate_shape(cube, r, EvalOptions{}).annotated);
  // No detected edges (above 90 degrees): nothing found of the annotation, nothing to count the other way.
  const ShapeMetrics none = evaluate_shape(cube, r, EvalOptions{.sharp_angle_deg = 91.0}, &bottom);
  CHECK(none.annotated_near_detector_1pct == 0.0);
  CHECK(std::isnan(none.detector_near_annotated_1pct));
}

TEST_CASE("qloss eval --split all --annotated: the annotated shapes alone, their columns filled, elsewhere empty") {
  const std::string data = tiny_dataset("annotated_eval");
  MatrixX3d V;
  MatrixX3i F;
  two_cubes(V, F);
  add_annotated_source(data, "part", V, F, kFeatures);
  add_annotated_source(data, "bad", V.topRows(8), F.topRows(12), kBadFeatures);
  const std::string run = train_fresh(tiny_config(data, temp_dir("annotated_eval_run"), 1));
  const std::string out = temp_dir("annotated_eval_out");
  REQUIRE(run_eval({run, "--split", "all", "--annotated", "--threads", "1", "--out", out}) == 0);
  const auto rows = read_csv(out + "/eval.csv");
  REQUIRE(rows.size() == 3);  // part c0, part c1 and bad c0 (its file does not fit): not the 6 spheres
  CHECK(rows.at("part_trimesh_000_c0").at("annotated_segments") == "4");
  CHECK(rows.at("part_trimesh_000_c1").at("annotated_segments") == "3");
  CHECK(rows.at("part_trimesh_000_c0").at("annotated_near_detector_1pct") == "1");
  for (const char* shape : {"part_trimesh_000_c0", "part_trimesh_000_c1"})
    for (const char* col : {"annotated_recall_1pct", "annotated_recall_2pct", "annotated_distance_mean",
                            "detector_near_annotated_1pct"}) {
      INFO(shape, " ", col);
      const double x = std::stod(rows.at(shape).at(col));
      CHECK(x >= 0.0);
      CHECK((x <= 1.0 || std::string(col) == "annotated_distance_mean"));
    }
  CHECK(rows.at("bad_trimesh_000_c0").at("annotated_recall_1pct") == "");
  CHECK(rows.at("bad_trimesh_000_c0").at("edge_recall_1pct") != "");
  const std::string md = read_file_bytes(out + "/eval.md");
  CHECK(md.find("## Against ABC's sharp-curve annotations\n\n2 of 3 shapes") != std::string::npos);
  CHECK(md.find("| part_trimesh_000_c1 |") != std::string::npos);
  CHECK(md.find("- " + data + "/raw/bad_features_000.yml: not used for bad_trimesh_000_c0") != std::string::npos);
  // The test split has no annotation: every row's annotation cells are empty, eval.md says nothing.
  const std::string test_out = temp_dir("annotated_eval_test");
  REQUIRE(run_eval({run, "--threads", "1", "--out", test_out}) == 0);
  const std::string csv = read_file_bytes(test_out + "/eval.csv");
  CHECK(csv.find(",corners,annotated_recall_1pct,annotated_recall_2pct,annotated_distance_mean,"
                 "annotated_near_detector_1pct,detector_near_annotated_1pct,annotated_segments\n") != std::string::npos);
  const auto test_rows = read_csv(test_out + "/eval.csv");  // every row as many cells as the header
  REQUIRE(test_rows.size() == 2);
  for (const auto& [shape, cells] : test_rows) {
    INFO(shape);
    CHECK(cells.at("corners") != "");
    for (const char* col : {"annotated_recall_1pct", "annotated_near_detector_1pct", "annotated_segments"}) CHECK(cells.at(col) == "");
  }
  CHECK(read_file_bytes(test_out + "/eval.md").find("annotations") == std::string::npos);
  CHECK_THROWS_WITH_AS(run_eval({run, "--annotated", "--threads", "1", "--out", test_out}),
                       doctest::Contains("no shape of the test split has an ABC features file"), qloss::Error);
}

TEST_CASE("sample annotation: a real ABC mesh, prepared as qloss prep does, gets its 87 sharp segments on its surface") {
  const std::string obj = shared_path("data/abc/ldXiao__PatchEmbed/00000655_d87d11d9c3ca4ee5a88797ae_trimesh_003.obj");
  if (obj.empty()) return skip("../shared/data/abc (00000655) not found (set QLOSS_SHARED)");
  MatrixX3d V;
  MatrixX3i F;
  read_mesh(obj, V, F);
  std::vector<MatrixX3d> Vs;
  std::vector<MatrixX3i> Fs;
  mesh_components(V, F, Vs, Fs);
  REQUIRE(Vs.size() == 1);
  PrepOptions o;
  double hausdorff = 0;
  const Sample s = component_sample(Vs[0], Fs[0], obj, 0, "00000655_c0", o, hausdorff);
  std::string note;
  const std::optional<SampleAnnotation> a = sample_annotation(s, note);
  REQUIRE_MESSAGE(a, note);
  CHECK(a->curves.E.rows() == 87);  // geometry/README.md's count
  // Raw vertices mapped into the frame lie on the raw surface there, which the sample's surface
  // follows within its recorded Hausdorff distance (metro includes every raw vertex).
  Eigen::VectorXd sq;
  Eigen::VectorXi face;
  MatrixX3d nearest;
  AabbTree(s.V, s.F).closest(a->curves.V, sq, face, nearest);
  MESSAGE("annotated vertices: ", a->curves.V.rows(), ", farthest from the sample's surface ", std::sqrt(sq.maxCoeff()),
          " (Hausdorff ", hausdorff, ")");
  CHECK(std::sqrt(sq.maxCoeff()) <= hausdorff + 1e-9);
}

}  // namespace qloss::test
