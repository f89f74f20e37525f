// test_embed.cpp: using the embedding (issue #16) — nearest rows, PCA, the quality measures on
// hand-made descriptors with known answers, the embedding file, and `qloss embed`, `nearest`,
// `interpolate` and `render --embedding` run on a model trained in the test (QLOSS_BINARY).
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/io/safetensors.h"
#include "geometry/read_ply.h"
#include "geometry/write_obj.h"
#include "tests/tools/run_qloss.h"
#include "tests/tools/tiny_dataset.h"
#include "tools/embedding/embedding.h"
#include "tools/embedding/embedding_map.h"
#include "tools/embedding/embedding_quality.h"
#include "tools/prep/prep_pipeline.h"
#include "tools/train/trained_model.h"

namespace qloss::test {

namespace fs = std::filesystem;

static bool no_tmp_files(const std::string& dir) {
  for (const auto& f : fs::recursive_directory_iterator(dir))
    if (f.path().extension() == ".tmp") return false;
  return true;
}

TEST_CASE("embed: nearest rows are sorted by L2 distance, ties to the lower row, skip left out") {
  Eigen::MatrixXd X(5, 2);
  X << 0, 0, 3, 0, 0, 1, 0, -1, 2, 2;
  const std::vector<Neighbour> n = nearest_rows(X, Eigen::RowVector2d(0, 0), 3);
  REQUIRE(n.size() == 3);
  CHECK(n[0].row == 0);
  CHECK(n[0].distance == 0.0);
  CHECK(n[1].row == 2);  // rows 2 and 3 tie at distance 1: the lower first
  CHECK(n[2].row == 3);
  const std::vector<Neighbour> m = nearest_rows(X, Eigen::RowVector2d(0, 0), 10, 0);
  REQUIRE(m.size() == 4);
  CHECK(m[0].row == 2);
  CHECK(m[3].row == 1);
  CHECK(m[3].distance == doctest::Approx(3.0));
}

TEST_CASE("embed: PCA finds the spread direction, explains its variance, fixes the sign") {
  // Points along u = (2, 3, -6) / 7 with a little spread along w = (3, -2, 0) / sqrt(13) (a and b are
  // centred and uncorrelated), offset by (5, 5, 5).
  Eigen::MatrixXd X(6, 3);
  const Eigen::RowVector3d u = Eigen::RowVector3d(2, 3, -6) / 7, w = Eigen::RowVector3d(3, -2, 0) / std::sqrt(13.0);
  const double a[6] = {-5, -3, -1, 1, 3, 5}, b[6] = {0.1, -0.1, 0, 0, -0.1, 0.1};
  for (int i = 0; i < 6; ++i) X.row(i) = Eigen::RowVector3d(5, 5, 5) + a[i] * u + b[i] * w;
  Eigen::Vector2d explained;
  const Eigen::MatrixX2d P = pca_2d(X, explained);
  // u's entry of largest magnitude, -6/7, is negative: the sign fix makes PC1 -u.
  for (int i = 0; i < 6; ++i) CHECK(P(i, 0) == doctest::Approx(-a[i]).epsilon(1e-9));
  CHECK(std::abs(P(0, 1)) == doctest::Approx(0.1).epsilon(1e-9));
  const double var1 = 70.0 / 5, var2 = 0.04 / 5;
  CHECK(explained(0) == doctest::Approx(var1 / (var1 + var2)).epsilon(1e-9));
  CHECK(explained(1) == doctest::Approx(var2 / (var1 + var2)).epsilon(1e-9));
  Eigen::Vector2d again;
  CHECK(pca_2d(-X, again).col(0).isApprox(P.col(0) * -1.0));  // -X: the direction flips, the sign rule holds
}

TEST_CASE("embed: k-NN accuracy, precision@5 and the copy test on descriptors with known answers") {
  // Train: five of kind a near x = 0, five of kind b near x = 10. Test: one a at 1 (all right), one
  // b at 2 (its nearest is an a, but 5-NN votes a: wrong both), one a at 9.6 with its 5 nearest all b.
  Eigen::MatrixXd train(10, 1), test(3, 1);
  std::vector<std::string> tl, ql = {"a", "b", "a"};
  for (int i = 0; i < 5; ++i) train(i, 0) = 0.1 * i, tl.push_back("a");
  for (int i = 0; i < 5; ++i) train(5 + i, 0) = 10 + 0.1 * i, tl.push_back("b");
  test << 1, 2, 9.6;
  const RetrievalScores s = retrieval_scores(train, tl, test, ql);
  CHECK(s.knn1 == doctest::Approx(1.0 / 3));
  CHECK(s.knn5 == doctest::Approx(1.0 / 3));
  CHECK(s.precision5 == doctest::Approx((1.0 + 0.0 + 0.0) / 3));
  // 5-NN: a 3-2 majority for b although an a is nearest; a 2-2 tie goes to the label met first.
  Eigen::MatrixXd t2(5, 1), q2(1, 1);
  t2 << 0, 1.5, 2, 2.5, 3;
  q2 << 0;
  CHECK(retrieval_scores(t2, {"a", "b", "a", "b", "b"}, q2, {"b"}).knn5 == 1.0);
  CHECK(retrieval_scores(t2, {"a", "b", "a", "b", "b"}, q2, {"b"}).knn1 == 0.0);
  CHECK(retrieval_scores(t2, {"a", "b", "a", "b", "c"}, q2, {"a"}).knn5 == 1.0);
  CHECK(retrieval_scores(t2, {"b", "a", "a", "b", "c"}, q2, {"a"}).knn5 == 0.0);
  // Copies: row 0's copy is nearer than row 1 is; row 2's copy is not.
  Eigen::MatrixXd X(3, 1), C(2, 1);
  X << 0, 1, 5;
  C << 0.5, 0.9;
  CHECK(copy_nearest_rate(X, C, {0, 2}) == 0.5);
}

TEST_CASE("embed: latents between two shapes, on the straight line and on the great circle") {
  const Eigen::VectorXd a = Eigen::Vector3d(2, 0, 0), b = Eigen::Vector3d(0, 4, 0);  // float results: 1e-6
  auto at = [&](double t, bool sphere) {
    const std::vector<float> z = latent_between(a, b, t, sphere);
    return Eigen::Vector3d(z[0], z[1], z[2]);
  };
  CHECK(at(0.5, false).isApprox(Eigen::Vector3d(1, 2, 0), 1e-6));
  CHECK(at(0.0, true).isApprox(a, 1e-6));
  CHECK(at(1.0, true).isApprox(b, 1e-6));
  const double r = 3 / std::sqrt(2.0);  // norm 3 = (2 + 4) / 2, half way round the quarter circle
  CHECK(at(0.5, true).isApprox(Eigen::Vector3d(r, r, 0), 1e-6));
  CHECK(at(0.25, true).normalized().isApprox(Eigen::Vector3d(std::cos(M_PI / 8), std::sin(M_PI / 8), 0), 1e-6));
  CHECK(at(0.25, true).norm() == doctest::Approx(2.5));
  const std::vector<float> same = latent_between(a, 3 * a, 0.5, true);  // one direction: no angle to divide by
  CHECK(Eigen::Vector3d(same[0], same[1], same[2]).isApprox(2 * a, 1e-6));
}

TEST_CASE("embed: the baseline descriptors — D2 histogram fractions and sorted box extents") {
  MatrixX3d V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 0, 0.5;  // pair distances 1, 0.5, sqrt(1.25)
  const Eigen::RowVectorXd h = d2_histogram(V, 4);  // bins of width 0.5 over [0, 2]
  CHECK(h.sum() == doctest::Approx(1.0));
  CHECK(h(1) == doctest::Approx(1.0 / 3));  // 0.5
  CHECK(h(2) == doctest::Approx(2.0 / 3));  // 1 and 1.118
  const Eigen::RowVectorXd e = box_extents(V);
  CHECK(e(0) == 1.0);
  CHECK(e(1) == 0.5);
  CHECK(e(2) == 0.0);
}

TEST_CASE("embed: labels come from recipes or folders, the file and its CSV round-trip") {
  Sample part, real, bare;
  part.metadata["source"] = "kind=flange seed=12 vertices=8000";
  real.metadata["source"] = "/data/abc/chunk_3/x.obj";
  bool is_part = false;
  CHECK(sample_label(part, is_part) == "flange");
  CHECK(is_part);
  CHECK(sample_label(real, is_part) == "chunk_3");
  CHECK_FALSE(is_part);
  CHECK(sample_label(bare, is_part) == "(none)");

  Embedding e;
  e.names = {"b_1", "a,2", "c_3"};
  e.splits = {"train", "test", "train"};
  e.labels = {"washer", "gear", "washer"};
  e.latent.resize(3, 2);
  e.latent << 0.1f, 0.0f, 1.0f / 3.0f, 2.5f, 0.0f, 7.0f;
  e.label_kind = "part kind";
  e.checkpoint = "run/last.safetensors";
  e.data = "data";
  const std::string dir = temp_dir("embed_file"), path = dir + "/emb.safetensors";
  save_embedding(path, e);
  const Embedding back = load_embedding(path);
  CHECK(back.names == e.names);
  CHECK(back.splits == e.splits);
  CHECK(back.labels == e.labels);
  CHECK(back.latent == e.latent);
  CHECK(back.label_kind == "part kind");
  const SafetensorsFile f = load_safetensors(path);
  CHECK(f.arrays.at("label").i64 == std::vector<int64_t>{1, 0, 1});  // labels sorted: gear, washer
  CHECK(f.metadata.at("labels") == "gear\nwasher");
  const std::string csv = bytes_of(dir + "/emb.csv");
  CHECK(csv == "name,split,label,z0,z1\nb_1,train,washer,0.100000001,0\n\"a,2\",test,gear,0.333333343,2.5\n"
               "c_3,train,washer,0,7\n");
  CHECK(no_tmp_files(dir));
  CHECK_THROWS_WITH_AS(load_embedding(dir + "/emb.csv"), doctest::Contains("emb.csv"), Error);
  const Image map = render_embedding_map(e, "test map");
  CHECK(map.width == 900);
  CHECK(render_embedding_map(e, "test map").rgb == map.rgb);
}

TEST_CASE("embed: a query mesh keeps its largest component, resampled and normalised") {
  MatrixX3d S;
  MatrixX3i SF;
  small_sphere(S, SF);
  MatrixX3d V(36, 3);
  MatrixX3i F(64, 3);
  V << S * 0.2, (S * 2.0).rowwise() + Eigen::RowVector3d(10, 0, 0);  // a small sphere, then a big one
  F << SF, SF.array() + 18;
  const Sample q = prepare_mesh(V, F, 30, "two.obj");
  CHECK(q.name == "two");
  CHECK(q.metadata.at("component") == "1");
  CHECK(q.V.rows() == 30);
  CHECK(q.V.rowwise().norm().maxCoeff() == doctest::Approx(1.0));
  CHECK(q.V.colwise().maxCoeff().isApprox(-q.V.colwise().minCoeff(), 1e-12));  // bounding box centred
  CHECK_THROWS_WITH_AS(prepare_mesh(MatrixX3d::Zero(3, 3), MatrixX3i::Zero(0, 3), 30, "empty.obj"),
                       doctest::Contains("empty.obj: no usable component"), Error);
}

// tiny_dataset's six spheres, labelled as two generated kinds (their recipes are not what made them).
static std::string kinds_dataset(const std::string& tag) {
  const std::string dir = tiny_dataset(tag);
  for (int i = 0; i < 6; ++i) {
    const std::string path = sample_path(dir, "shape" + std::to_string(i));
    Sample s = load_sample(path);
    s.metadata["source"] = std::string("kind=") + (i % 2 ? "washer" : "plate") + " seed=" + std::to_string(i) + " vertices=8000";
    save_sample(path, s);
  }
  return dir;
}

TEST_CASE("embed, nearest, interpolate, render --embedding: a trained tiny run end to end") {
  const std::string data = kinds_dataset("embed_cli"), base = temp_dir("embed_cli"), run = base + "/run";
  fs::create_directories(run);
  REQUIRE(run_training(tiny_config(data, run, 1), false) == 0);
  TrainedModel t = load_trained(run);

  // embed: the rows are the model's latents, train then test, and the bytes repeat.
  const Ran embed = run_qloss("embed " + run + " --out " + base + "/emb.safetensors --report --threads 1");
  REQUIRE_MESSAGE(embed.code == 0, embed.output);
  CHECK(embed.output.find("| latent (this model) | 16 |") != std::string::npos);
  CHECK(embed.output.find("| D2 histogram of the input points | 32 |") != std::string::npos);
  CHECK(embed.output.find("| chance (a random train shape) | - | 0.500 | - | 0.500 | - |") != std::string::npos);
  const Embedding e = load_embedding(base + "/emb.safetensors");
  REQUIRE(e.latent.rows() == 6);
  CHECK(e.names == std::vector<std::string>{"shape0", "shape1", "shape2", "shape3", "shape4", "shape5"});
  CHECK(e.splits[3] == "train");
  CHECK(e.splits[4] == "test");
  CHECK(e.labels[0] == "plate");
  CHECK(e.labels[1] == "washer");
  CHECK(e.label_kind == "part kind");
  for (int i = 0; i < 6; ++i) {
    const std::vector<float> z = encode_shape(*t.model, load_sample(sample_path(data, e.names[size_t(i)])).V);
    CHECK(Eigen::Map<const Eigen::RowVectorXf>(z.data(), 16) == e.latent.row(i));
  }
  CHECK(fs::exists(base + "/emb.csv"));
  CHECK(fs::exists(base + "/emb.report.md"));
  REQUIRE(run_qloss("embed " + run + " --split test --out " + base + "/again/emb.safetensors").code == 0);
  const Embedding test_only = load_embedding(base + "/again/emb.safetensors");
  CHECK(test_only.latent == e.latent.bottomRows(2));  // a shape's latent does not depend on the others
  CHECK(no_tmp_files(base));
  // Killed in the middle of writing it again, the embedding stays the complete old file.
  const std::string before = bytes_of(base + "/emb.safetensors");
  const Ran killed = run_qloss("embed " + run + " --split train --out " + base + "/emb.safetensors", "QLOSS_TEST_CRASH=1:100");
  CHECK_MESSAGE(killed.code == 128 + 9, killed.output);
  CHECK(bytes_of(base + "/emb.safetensors") == before);

  // nearest: a sample (left out of its own neighbours) and a mesh file prepared on the fly.
  const Ran near = run_qloss("nearest " + run + " " + sample_path(data, "shape4") + " --k 3 --out " + base + "/n.png");
  REQUIRE_MESSAGE(near.code == 0, near.output);
  const std::vector<Neighbour> want =
      nearest_rows(e.latent.cast<double>(), e.latent.row(4).cast<double>(), 3, 4);
  std::istringstream lines(near.output);
  std::string line;
  std::getline(lines, line);
  CHECK(line == "query shape4 (plate), itself left out");
  std::getline(lines, line);
  for (const Neighbour& n : want) {
    REQUIRE(std::getline(lines, line));
    CHECK_MESSAGE(line.find(e.names[size_t(n.row)]) != std::string::npos, near.output);
  }
  CHECK(fs::file_size(base + "/n.png") > 1000);
  Sample s5 = load_sample(sample_path(data, "shape5"));
  write_obj(base + "/query.obj", s5.V * 3.0, s5.F);  // another scale: prep normalises it back
  const Ran mesh = run_qloss("nearest " + run + " " + base + "/query.obj --embeddings " + base + "/emb.safetensors --k 1");
  REQUIRE_MESSAGE(mesh.code == 0, mesh.output);
  CHECK_MESSAGE(mesh.output.find("\n   1  ") != std::string::npos, mesh.output);
  CHECK_MESSAGE(mesh.output.find("  shape5  washer\n") != std::string::npos, mesh.output);

  // interpolate: t = 0 and t = 1 decode A's and B's own latents, as reconstruct does.
  const std::string a = sample_path(data, "shape0"), b = sample_path(data, "shape3");
  for (const char* how : {"", " --sphere"}) {
    const std::string out = base + "/interp" + (how[0] ? "_sphere" : "");
    const Ran r = run_qloss("interpolate " + run + " " + a + " " + b + " --steps 3 --out " + out + how);
    REQUIRE_MESSAGE(r.code == 0, r.output);
    for (const auto& [file, shape] : {std::pair{"/step_00_points.ply", a}, std::pair{"/step_02_points.ply", b}}) {
      MatrixX3d P;
      MatrixX3i F;
      read_ply(out + file, P, F);
      const Reconstruction want_r = reconstruct(*t.model, load_sample(shape).V);
      CHECK_MESSAGE((P - want_r.points).cwiseAbs().maxCoeff() < 1e-6, out, file);
    }
    CHECK(fs::exists(out + "/step_01_patches.obj"));
    CHECK(fs::exists(out + "/interpolation.png"));
    CHECK(no_tmp_files(out));
  }
  // render --embedding: the map of the file, the same bytes twice.
  REQUIRE(run_qloss("render --embedding " + base + "/emb.safetensors --out " + base + "/map.png").code == 0);
  const std::string map = bytes_of(base + "/map.png");
  REQUIRE(run_qloss("render --embedding " + base + "/emb.safetensors --out " + base + "/map2.png").code == 0);
  CHECK(bytes_of(base + "/map2.png") == map);

  // A dataset without samples is a usage error (exit 2); failures (exit 1) name what is wrong.
  fs::create_directories(base + "/empty");
  std::ofstream(base + "/empty/train.txt");
  std::ofstream(base + "/empty/test.txt");
  const Ran empty = run_qloss("embed " + run + " --data " + base + "/empty --out " + base + "/x.safetensors");
  CHECK_MESSAGE((empty.code == 2 && empty.output.find("lists no samples") != std::string::npos &&
                 empty.output.find("usage: qloss embed") != std::string::npos),
                empty.output);
  const Ran missing = run_qloss("nearest " + run + " " + base + "/no_such.obj");
  CHECK_MESSAGE((missing.code == 1 && missing.output.find("no_such.obj: no such file") != std::string::npos),
                missing.output);
  const Ran no_run = run_qloss("embed " + base + "/no_run --out " + base + "/x.safetensors");
  CHECK_MESSAGE((no_run.code == 1 && no_run.output.find("no_run") != std::string::npos), no_run.output);
  const Ran not_emb = run_qloss("render --embedding " + base + "/emb.csv --out " + base + "/x.png");
  CHECK_MESSAGE(not_emb.code == 1, not_emb.output);
}

}  // namespace qloss::test
