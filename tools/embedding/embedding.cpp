// embedding.cpp: encoding datasets, the embedding file, nearest rows and PCA (embedding.h).
#include "tools/embedding/embedding.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "core/io/safetensors.h"
#include "geometry/parts/parts.h"
#include "geometry/read_mesh.h"
#include "tools/prep/prep_pipeline.h"
#include "tools/train/progress.h"
#include "tools/train/trained_model.h"

namespace qloss {

namespace fs = std::filesystem;

std::string sample_label(const Sample& s, bool& is_part) {
  const auto it = s.metadata.find("source");
  is_part = false;
  if (it == s.metadata.end() || it->second.empty()) return "(none)";
  if (it->second.rfind("kind=", 0) == 0) {
    try {
      const PartRecipe r = parse_part_recipe(it->second);
      is_part = true;
      return r.kind;
    } catch (const Error&) {
      // not a recipe after all: a file whose path starts "kind="
    }
  }
  const std::string folder = fs::path(it->second).parent_path().filename().string();
  return folder.empty() ? "." : folder;
}

Embedding embed_samples(AutoEncoder& model, const std::vector<Sample>& samples, const std::vector<std::string>& splits,
                        bool progress) {
  QLOSS_CHECK(samples.size() == splits.size(), "embed_samples: ", samples.size(), " samples but ", splits.size(), " splits");
  Embedding e;
  e.latent.resize(Eigen::Index(samples.size()), model.config.latent);
  Progress bar(int64_t(samples.size()), "shapes");
  size_t parts = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const std::vector<float> z = encode_shape(model, samples[i].V);
    e.latent.row(Eigen::Index(i)) = Eigen::Map<const Eigen::RowVectorXf>(z.data(), Eigen::Index(z.size()));
    bool is_part = false;
    e.names.push_back(samples[i].name);
    e.splits.push_back(splits[i]);
    e.labels.push_back(sample_label(samples[i], is_part));
    parts += is_part;
    if (progress) bar.update(int64_t(i + 1), samples[i].name);
  }
  if (progress) bar.finish("encoded");
  e.label_kind = parts == samples.size() ? "part kind" : parts == 0 ? "source folder" : "part kind or source folder";
  return e;
}

Embedding embed_dataset(AutoEncoder& model, const std::string& dir, const std::string& split, bool progress) {
  QLOSS_CHECK(split == "all" || split == "train" || split == "test", "embed_dataset: unknown split '", split, "'");
  std::vector<std::string> splits;
  std::vector<Sample> samples;
  for (const char* part : {"train", "test"}) {
    if (split != "all" && split != part) continue;
    for (const std::string& name : read_split(dir, part)) {
      samples.push_back(load_sample(sample_path(dir, name)));
      splits.push_back(part);
      if (samples.back().V.rows() != samples.front().V.rows())
        throw UsageError(dir + ": sample '" + name + "' has " + std::to_string(samples.back().V.rows()) +
                         " vertices, expected " + std::to_string(samples.front().V.rows()) + " (as the first sample)");
    }
  }
  if (samples.empty()) throw UsageError(dir + ": the " + split + " split lists no samples");
  check_vertices_for_k(dir, samples.front().V.rows(), model.config.k);
  Embedding e = embed_samples(model, samples, splits, progress);
  e.data = dir;
  return e;
}

std::string embedding_csv_path(const std::string& path) { return fs::path(path).replace_extension(".csv").string(); }

static std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (size_t i = 0; i < items.size(); ++i) text += (i ? "\n" : "") + items[i];
  return text;
}

static std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  if (text.back() == '\n') out.push_back("");
  return out;
}

static void check_one_line(const std::string& what, const std::string& item) {
  QLOSS_CHECK(item.find('\n') == std::string::npos && item.find('\r') == std::string::npos, "save_embedding: ", what,
              " '", item, "' holds a line break");
}

// A CSV field: quoted (with "" for ") when it holds a comma or a quote.
static std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void save_embedding(const std::string& path, const Embedding& e) {
  const int64_t S = e.latent.rows(), L = e.latent.cols();
  QLOSS_CHECK(S >= 1 && int64_t(e.names.size()) == S && int64_t(e.splits.size()) == S && int64_t(e.labels.size()) == S,
              "save_embedding: ", S, " latents for ", e.names.size(), " names, ", e.splits.size(), " splits and ",
              e.labels.size(), " labels");
  for (size_t i = 0; i < e.names.size(); ++i) {
    check_one_line("name", e.names[i]);
    check_one_line("label", e.labels[i]);
    check_one_line("split", e.splits[i]);
  }
  const std::set<std::string> distinct(e.labels.begin(), e.labels.end());
  const std::vector<std::string> labels(distinct.begin(), distinct.end());
  std::vector<int64_t> label(static_cast<size_t>(S));
  for (int64_t s = 0; s < S; ++s)
    label[size_t(s)] = std::lower_bound(labels.begin(), labels.end(), e.labels[size_t(s)]) - labels.begin();
  save_safetensors(path, {{"latent", "F32", {S, L}, e.latent.data()}, {"label", "I64", {S}, label.data()}},
                   {{"format", "qloss-embedding-1"},
                    {"names", joined(e.names)},
                    {"splits", joined(e.splits)},
                    {"labels", joined(labels)},
                    {"label_kind", e.label_kind},
                    {"checkpoint", e.checkpoint},
                    {"data", e.data}});
  std::string csv = "name,split,label";
  for (int64_t j = 0; j < L; ++j) csv += ",z" + std::to_string(j);
  csv += "\n";
  char buf[32];
  for (int64_t s = 0; s < S; ++s) {
    csv += csv_field(e.names[size_t(s)]) + "," + e.splits[size_t(s)] + "," + csv_field(e.labels[size_t(s)]);
    for (int64_t j = 0; j < L; ++j) {
      std::snprintf(buf, sizeof buf, ",%.9g", double(e.latent(s, j)));
      csv += buf;
    }
    csv += "\n";
  }
  write_file_atomically(embedding_csv_path(path), csv);
}

Embedding load_embedding(const std::string& path) {
  const SafetensorsFile f = load_safetensors(path);
  auto meta = [&](const char* key) {
    const auto it = f.metadata.find(key);
    QLOSS_CHECK(it != f.metadata.end(), path, ": no metadata '", key, "' (is it an embedding written by qloss embed?)");
    return it->second;
  };
  QLOSS_CHECK(meta("format") == "qloss-embedding-1", path, ": format '", meta("format"),
              "', expected 'qloss-embedding-1'");
  const auto latent = f.arrays.find("latent"), label = f.arrays.find("label");
  QLOSS_CHECK(latent != f.arrays.end() && latent->second.dtype == "F32" && latent->second.shape.size() == 2, path,
              ": expected an F32 (S, L) tensor 'latent'");
  const int64_t S = latent->second.shape[0], L = latent->second.shape[1];
  QLOSS_CHECK(S >= 1 && L >= 1, path, ": 'latent' is empty (", S, " by ", L, ")");
  QLOSS_CHECK(label != f.arrays.end() && label->second.dtype == "I64" && label->second.shape == std::vector<int64_t>{S},
              path, ": expected an I64 (", S, ") tensor 'label'");
  Embedding e;
  e.latent = Eigen::Map<const LatentMatrix>(latent->second.f32.data(), S, L);
  e.names = split_lines(meta("names"));
  e.splits = split_lines(meta("splits"));
  const std::vector<std::string> labels = split_lines(meta("labels"));
  QLOSS_CHECK(int64_t(e.names.size()) == S && int64_t(e.splits.size()) == S, path, ": ", e.names.size(), " names and ",
              e.splits.size(), " splits for ", S, " latents");
  for (int64_t s = 0; s < S; ++s) {
    const int64_t l = label->second.i64[size_t(s)];
    QLOSS_CHECK(l >= 0 && l < int64_t(labels.size()), path, ": label ", l, " of row ", s, " is not one of the ",
                labels.size(), " labels");
    e.labels.push_back(labels[size_t(l)]);
  }
  e.label_kind = meta("label_kind");
  e.checkpoint = meta("checkpoint");
  e.data = meta("data");
  return e;
}

std::vector<Neighbour> nearest_rows(const Eigen::MatrixXd& X, const Eigen::RowVectorXd& q, int64_t k, int64_t skip) {
  QLOSS_CHECK(X.cols() == q.size(), "nearest_rows: rows of ", X.cols(), " values, a query of ", q.size());
  std::vector<Neighbour> all;
  for (Eigen::Index r = 0; r < X.rows(); ++r)
    if (r != skip) all.push_back({int64_t(r), (X.row(r) - q).norm()});
  const size_t n = std::min(all.size(), size_t(std::max<int64_t>(k, 0)));
  std::partial_sort(all.begin(), all.begin() + std::ptrdiff_t(n), all.end(), [](const Neighbour& a, const Neighbour& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.row < b.row);
  });
  all.resize(n);
  return all;
}

Eigen::MatrixX2d pca_2d(const Eigen::MatrixXd& X, Eigen::Vector2d& explained) {
  QLOSS_CHECK(X.rows() >= 2 && X.cols() >= 2, "pca_2d: expected at least 2 rows of at least 2 values, got ", X.rows(),
              " by ", X.cols());
  const Eigen::MatrixXd C = X.rowwise() - X.colwise().mean();
  const Eigen::MatrixXd cov = C.transpose() * C / double(X.rows() - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov);
  QLOSS_CHECK(solver.info() == Eigen::Success, "pca_2d: the eigen-decomposition of the covariance failed");
  const Eigen::Index L = X.cols();
  Eigen::MatrixXd W(L, 2);
  const double total = std::max(solver.eigenvalues().sum(), 0.0);
  for (int c = 0; c < 2; ++c) {  // eigenvalues ascend: the last two, largest first
    Eigen::VectorXd v = solver.eigenvectors().col(L - 1 - c);
    Eigen::Index biggest = 0;
    for (Eigen::Index i = 1; i < L; ++i)
      if (std::abs(v(i)) > std::abs(v(biggest))) biggest = i;
    if (v(biggest) < 0) v = -v;
    W.col(c) = v;
    explained(c) = total > 0 ? std::max(solver.eigenvalues()(L - 1 - c), 0.0) / total : 0.0;
  }
  return C * W;
}

std::vector<float> latent_between(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double t, bool sphere) {
  QLOSS_CHECK(a.size() == b.size(), "latent_between: latents of ", a.size(), " and ", b.size(), " values");
  Eigen::VectorXd z = (1 - t) * a + t * b;
  if (sphere) {
    const double na = a.norm(), nb = b.norm();
    QLOSS_CHECK(na > 0 && nb > 0, "latent_between: a latent of norm 0 has no direction for the great circle");
    const Eigen::VectorXd ua = a / na, ub = b / nb;
    const double w = std::acos(std::clamp(ua.dot(ub), -1.0, 1.0));
    const Eigen::VectorXd dir = w < 1e-9 ? ua : Eigen::VectorXd((std::sin((1 - t) * w) * ua + std::sin(t * w) * ub) / std::sin(w));
    z = dir * ((1 - t) * na + t * nb);
  }
  std::vector<float> out(size_t(z.size()));
  for (Eigen::Index i = 0; i < z.size(); ++i) out[size_t(i)] = float(z(i));
  return out;
}

Sample load_query(const std::string& path, int vertices) {
  QLOSS_CHECK(fs::exists(path), path, ": no such file");
  if (fs::path(path).extension() == ".safetensors") return load_sample(path);
  MatrixX3d V;
  MatrixX3i F;
  read_mesh(path, V, F);
  return prepare_mesh(V, F, vertices, path);
}

int run_vertex_count(const std::string& data, int fallback) {
  try {
    const std::vector<std::string> names = read_split(data, "train");
    if (!names.empty()) return int(load_sample(sample_path(data, names.front())).V.rows());
  } catch (const std::exception&) {
    // the dataset moved or is gone: the fallback
  }
  return fallback;
}

}  // namespace qloss
