// test_prep.cpp: `qloss prep` in-process — the split, synthetic and real datasets, resuming, and
// bad inputs that must not stop the batch (tools/prep/prep_pipeline.h, tools/prep/prep_split.h).
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/parallel.h"
#include "geometry/normalize_unit_sphere.h"
#include "geometry/parts/parts.h"
#include "geometry/read_mesh.h"
#include "geometry/write_obj.h"
#include "tests/test_util.h"
#include "tools/prep/prep_pipeline.h"
#include "tools/prep/prep_split.h"
#include "tools/train/sample.h"

using namespace qloss;
namespace fs = std::filesystem;

namespace {

std::string file_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

PrepOptions quiet(int vertices) {
  PrepOptions o;
  o.vertices = vertices;
  o.progress = false;
  return o;
}

const PrepRow* row_of(const PrepResult& r, const std::string& source_end, int component) {
  for (const PrepRow& row : r.rows)
    if (row.component == component && row.source.size() >= source_end.size() &&
        row.source.compare(row.source.size() - source_end.size(), source_end.size(), source_end) == 0)
      return &row;
  return nullptr;
}

// Every file of a prepared folder except manifest.tsv (it records timings), by name.
std::map<std::string, std::string> dataset_bytes(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "manifest.tsv")
      files[fs::relative(e.path(), dir).string()] = file_text(e.path());
  return files;
}

}  // namespace

TEST_CASE("prep: names are sanitised and the split depends on each name only") {
  CHECK(sanitize_name("a b/c:d.obj-x_1") == "a_b_c_d.obj-x_1");
  CHECK(sanitize_name("") == "_");
  CHECK(sanitize_name("..") == "._");  // never a name read_split refuses (tools/train/sample.h)
  CHECK(sanitize_name("a...b") == "a._.b");
  CHECK(fnv1a64("") == 14695981039346656037ull);
  CHECK(fnv1a64("a") == 0xaf63dc4c8601ec8cull);  // the published FNV-1a 64 test vector

  std::vector<std::string> names;
  for (int i = 0; i < 200; ++i) names.push_back("part_" + std::to_string(i) + "_c0");
  std::vector<std::string> train, test, train2, test2;
  split_train_test(names, 0.25, 7, train, test);
  CHECK(train.size() + test.size() == names.size());
  CHECK(test.size() > 30);
  CHECK(test.size() < 70);
  CHECK(std::is_sorted(train.begin(), train.end()));
  CHECK(std::is_sorted(test.begin(), test.end()));
  // A bigger dataset never moves a sample between splits.
  std::vector<std::string> more = names;
  for (int i = 0; i < 50; ++i) more.push_back("other_" + std::to_string(i) + "_c0");
  split_train_test(more, 0.25, 7, train2, test2);
  for (const std::string& t : test) CHECK(std::binary_search(test2.begin(), test2.end(), t));
  for (const std::string& t : train) CHECK(std::binary_search(train2.begin(), train2.end(), t));

  // Small datasets: at least one test sample from 2 on, at least 2 train samples from 3 on.
  split_train_test({"a", "b"}, 1e-9, 1, train, test);
  CHECK(test.size() == 1);
  CHECK(train.size() == 1);
  split_train_test({"a", "b", "c"}, 1.0, 1, train, test);
  CHECK(test.size() == 1);
  CHECK(train.size() == 2);
  split_train_test({"a"}, 0.5, 1, train, test);
  CHECK(train == std::vector<std::string>{"a"});
  split_train_test({"a", "b", "c"}, 0.0, 1, train, test);
  CHECK(test.empty());
}

TEST_CASE("prep: synthetic parts become exact-count unit-sphere samples, the same at any thread count") {
  const std::string dir = test::temp_dir("prep_synthetic"), dir2 = test::temp_dir("prep_synthetic_2t");
  const int threads = num_threads();
  set_num_threads(1);
  const PrepResult r = prepare_synthetic(3, dir, quiet(300));
  set_num_threads(2);
  prepare_synthetic(3, dir2, quiet(300));
  set_num_threads(threads);

  REQUIRE(r.rows.size() == 3);
  CHECK(prep_exit_code(r) == 0);
  std::vector<std::string> all = r.train;
  all.insert(all.end(), r.test.begin(), r.test.end());
  std::sort(all.begin(), all.end());
  CHECK(all.size() == 3);
  CHECK(r.test.size() == 1);
  CHECK(r.train.size() == 2);
  CHECK(read_split(dir, "train") == r.train);
  CHECK(read_split(dir, "test") == r.test);
  const std::vector<PartRecipe> recipes = default_part_recipes(3, PrepOptions{}.seed);
  for (size_t i = 0; i < 3; ++i) {
    const PrepRow& row = r.rows[i];
    CAPTURE(row.name);
    CHECK(row.status == "kept");
    CHECK(row.source == part_recipe_line(recipes[i]));
    CHECK(row.name == recipes[i].kind + "_" + std::to_string(recipes[i].seed) + "_c0");
    const Sample s = load_sample(sample_path(dir, row.name));
    CHECK(s.V.rows() == 300);
    CHECK(s.V.rowwise().norm().maxCoeff() == doctest::Approx(1.0).epsilon(1e-6));
    CHECK(s.metadata.at("source") == row.source);
    CHECK(s.metadata.at("component") == "0");
    CHECK(std::stoll(s.metadata.at("input_vertices")) == row.input_vertices);
    CHECK(std::stod(s.metadata.at("hausdorff")) >= 0.0);
    CHECK(row.hausdorff < 0.05);  // 8000 -> 300 vertices: a coarse but faithful copy
  }
  std::string recipe_lines;
  for (const PartRecipe& recipe : recipes) recipe_lines += part_recipe_line(recipe) + "\n";
  CHECK(file_text(fs::path(dir) / "recipes.txt") == recipe_lines);
  const std::string manifest = file_text(fs::path(dir) / "manifest.tsv");
  CHECK(manifest.rfind("source\tcomponent\tstatus\tinput_vertices\tinput_faces\toutput_vertices\thausdorff\t", 0) == 0);
  CHECK(std::count(manifest.begin(), manifest.end(), '\n') == 4);
  CHECK(dataset_bytes(dir) == dataset_bytes(dir2));  // samples, splits and recipes, byte for byte
}

TEST_CASE("prep: a second run skips what is prepared and remakes what is damaged") {
  const std::string dir = test::temp_dir("prep_resume");
  prepare_synthetic(3, dir, quiet(300));
  const std::map<std::string, std::string> first = dataset_bytes(dir);

  const PrepResult again = prepare_synthetic(3, dir, quiet(300));
  for (const PrepRow& row : again.rows) CHECK(row.skipped);
  CHECK(prep_summary(again, {}).find("3 skipped (already prepared)") != std::string::npos);
  CHECK(dataset_bytes(dir) == first);

  const std::string damaged = sample_path(dir, again.rows[1].name);
  fs::resize_file(damaged, fs::file_size(damaged) / 2);
  const PrepResult third = prepare_synthetic(3, dir, quiet(300));
  CHECK(third.rows[0].skipped);
  CHECK(!third.rows[1].skipped);
  CHECK(third.rows[1].status == "kept");
  CHECK(third.rows[2].skipped);
  CHECK(dataset_bytes(dir) == first);

  // Another vertex count is another dataset: nothing is skipped.
  const PrepResult other = prepare_synthetic(3, dir, quiet(320));
  for (const PrepRow& row : other.rows) CHECK(!row.skipped);
  CHECK(load_sample(sample_path(dir, other.rows[0].name)).V.rows() == 320);
}

TEST_CASE("prep: bad files and tiny components are reported, and the others still prepare") {
  const std::string in = test::temp_dir("prep_bad_inputs"), out = test::temp_dir("prep_bad_inputs_out");
  MatrixX3d V;
  MatrixX3i F;
  make_part({"washer", 5, 1000}, V, F);
  write_obj(in + "/good.obj", V, F);
  // good + a tetrahedron (too few vertices to keep) + a lone triangle (degenerate) far away.
  const Eigen::Index n = V.rows(), m = F.rows();
  MatrixX3d W(n + 7, 3);
  MatrixX3i G(m + 5, 3);
  W << V, 10, 0, 0, 11, 0, 0, 10, 1, 0, 10, 0, 1, 20, 0, 0, 21, 0, 0, 20, 1, 0;
  G.topRows(m) = F;
  G.bottomRows(5) << n, n + 2, n + 1, n, n + 1, n + 3, n, n + 3, n + 2, n + 1, n + 2, n + 3, n + 4, n + 5, n + 6;
  fs::create_directories(in + "/sub");
  write_obj(in + "/sub/mixed part.obj", W, G);
  std::ofstream(in + "/sub/garbage.obj") << "v 1 2 oops\nf 1 2 3\n";
  std::ofstream(in + "/notes.txt") << "not a mesh\n";

  std::vector<std::string> problems;
  const std::string missing = in + "/missing.stl";
  const std::vector<PrepSource> sources = mesh_sources({in, missing}, problems);
  CHECK(problems.empty());
  REQUIRE(sources.size() == 4);  // good.obj, missing.stl, sub/garbage.obj, sub/mixed part.obj
  const PrepResult r = prepare_dataset(sources, out, quiet(300));
  const PrepRow* good = row_of(r, "/good.obj", 0);
  const PrepRow* garbage = row_of(r, "/garbage.obj", -1);
  const PrepRow* lost = row_of(r, "/missing.stl", -1);
  REQUIRE(good);
  REQUIRE(garbage);
  REQUIRE(lost);
  CHECK(good->status == "kept");
  CHECK(garbage->status.rfind("failed:", 0) == 0);
  CHECK(garbage->status.find("garbage.obj") != std::string::npos);  // the reader names the file
  CHECK(lost->status.rfind("failed:", 0) == 0);
  const PrepRow* mixed0 = row_of(r, "/mixed part.obj", 0);
  const PrepRow* tetra = row_of(r, "/mixed part.obj", 1);
  const PrepRow* triangle = row_of(r, "/mixed part.obj", 2);
  REQUIRE(mixed0);
  REQUIRE(tetra);
  REQUIRE(triangle);
  CHECK(mixed0->status == "kept");
  CHECK(mixed0->name == "mixed_part_c0");
  CHECK(tetra->status == "dropped:under-100-vertices");
  CHECK(triangle->status == "dropped:fewer-than-4-vertices");
  CHECK(r.train.size() + r.test.size() == 2);
  CHECK(r.named_failed);  // missing.stl was named on the command line
  CHECK(prep_exit_code(r) == 1);
  const std::string summary = prep_summary(r, problems);
  CHECK(summary.find("2 of 4 meshes read (2 failed)") != std::string::npos);
  CHECK(summary.find("1 under-100-vertices") != std::string::npos);
  CHECK(summary.find("missing.stl") != std::string::npos);

  // Found in a folder, a bad file is only reported; a folder without meshes is a problem.
  fs::create_directories(in + "/empty");
  problems.clear();
  const PrepResult folder_only = prepare_dataset(mesh_sources({in + "/sub", in + "/empty"}, problems), out, quiet(300));
  CHECK(problems.size() == 1);
  CHECK(!folder_only.named_failed);
  CHECK(prep_exit_code(folder_only) == 0);
  problems.clear();
  CHECK(prep_exit_code(prepare_dataset(mesh_sources({in + "/empty"}, problems), out, quiet(300))) == 1);
}

TEST_CASE("prep: files sharing a stem get distinct names") {
  const std::string in = test::temp_dir("prep_stems");
  std::vector<std::string> problems;
  for (const char* p : {"/a/part.obj", "/b/part.obj", "/b/other.obj"}) {
    fs::create_directories(fs::path(in + p).parent_path());
    std::ofstream(in + p) << "v 0 0 0\n";
  }
  const std::vector<PrepSource> s = mesh_sources({in}, problems);
  REQUIRE(s.size() == 3);
  CHECK(s[0].stem.rfind("part_", 0) == 0);
  CHECK(s[2].stem.rfind("part_", 0) == 0);
  CHECK(s[0].stem != s[2].stem);
  CHECK(s[1].stem == "other");
}

TEST_CASE("prep: the paper's sample passes through and every ABC mesh prepares") {
  const std::string folder = test::shared_path("data/abc"),
                    sample = test::shared_path("data/abc/nitinagarwal__QuadricLoss/sample.obj");
  if (folder.empty() || sample.empty()) {
    return test::skip("../shared/data/abc not found");
  }
  const std::string dir = test::temp_dir("prep_abc");
  std::vector<std::string> problems;
  const PrepResult r = prepare_dataset(mesh_sources({folder}, problems), dir, quiet(2500));
  CHECK(problems.empty());
  CHECK(r.sources >= 17);
  for (const PrepRow& row : r.rows) {
    CAPTURE(row.source);
    CAPTURE(row.component);
    CHECK(row.status.rfind("failed:", 0) != 0);
  }
  CHECK(prep_exit_code(r) == 0);
  CHECK(load_split(dir, "train", 2500).size() + load_split(dir, "test", 2500).size() >= 17);

  const PrepRow* s = row_of(r, "/sample.obj", 0);
  REQUIRE(s);
  CHECK(s->status == "kept");
  CHECK(s->hausdorff < 1e-6);
  MatrixX3d V, U;
  MatrixX3i F;
  read_mesh(sample, V, F);
  normalize_unit_sphere(V, U);
  const Sample out = load_sample(sample_path(dir, s->name));
  REQUIRE(out.V.rows() == 2500);
  CHECK((out.V - U).cwiseAbs().maxCoeff() < 1e-6);  // float32 rounding only
  CHECK(out.F == F);
}
