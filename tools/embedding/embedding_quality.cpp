// embedding_quality.cpp: k-NN classification, precision@5 and the augmented-copy check on the
// latent and on two trivial descriptors (embedding_quality.h).
#include "tools/embedding/embedding_quality.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "core/error.h"
#include "core/rng.h"
#include "tools/train/augment.h"
#include "tools/prep/prep_split.h"
#include "tools/train/trained_model.h"

namespace qloss {

// The label most of the neighbours carry; a tie goes to the label met first (nearest first).
static const std::string& vote(const std::vector<Neighbour>& near, const std::vector<std::string>& labels) {
  std::map<std::string, int> count;
  for (const Neighbour& n : near) ++count[labels[size_t(n.row)]];
  const std::string* best = &labels[size_t(near.front().row)];
  for (const Neighbour& n : near)
    if (count[labels[size_t(n.row)]] > count[*best]) best = &labels[size_t(n.row)];
  return *best;
}

RetrievalScores retrieval_scores(const Eigen::MatrixXd& train, const std::vector<std::string>& train_labels,
                                 const Eigen::MatrixXd& test, const std::vector<std::string>& test_labels) {
  QLOSS_CHECK(train.rows() >= 1 && size_t(train.rows()) == train_labels.size() &&
                  size_t(test.rows()) == test_labels.size() && train.cols() == test.cols(),
              "retrieval_scores: ", train.rows(), " by ", train.cols(), " train rows with ", train_labels.size(),
              " labels, ", test.rows(), " by ", test.cols(), " test rows with ", test_labels.size());
  RetrievalScores s;
  for (Eigen::Index q = 0; q < test.rows(); ++q) {
    const std::string& truth = test_labels[size_t(q)];
    const std::vector<Neighbour> near = nearest_rows(train, test.row(q), 5);
    s.knn1 += train_labels[size_t(near.front().row)] == truth;
    s.knn5 += vote(near, train_labels) == truth;
    int same = 0;
    for (const Neighbour& n : near) same += train_labels[size_t(n.row)] == truth;
    s.precision5 += double(same) / double(near.size());
  }
  const double Q = double(std::max<Eigen::Index>(test.rows(), 1));
  s.knn1 /= Q;
  s.knn5 /= Q;
  s.precision5 /= Q;
  return s;
}

double copy_nearest_rate(const Eigen::MatrixXd& X, const Eigen::MatrixXd& copies, const std::vector<int64_t>& rows) {
  QLOSS_CHECK(size_t(copies.rows()) == rows.size() && copies.cols() == X.cols(), "copy_nearest_rate: ", copies.rows(),
              " copies of ", copies.cols(), " values for ", rows.size(), " rows of ", X.cols());
  if (rows.empty()) return 0.0;
  int64_t nearer = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Eigen::RowVectorXd x = X.row(Eigen::Index(rows[i]));
    const std::vector<Neighbour> other = nearest_rows(X, x, 1, rows[i]);
    nearer += other.empty() || (copies.row(Eigen::Index(i)) - x).norm() < other.front().distance;
  }
  return double(nearer) / double(rows.size());
}

Eigen::RowVectorXd d2_histogram(const MatrixX3d& V, int bins) {
  QLOSS_CHECK(V.rows() >= 2 && bins >= 1, "d2_histogram: expected at least 2 points and 1 bin, got ", V.rows(),
              " and ", bins);
  std::vector<int64_t> count(size_t(bins), 0);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (Eigen::Index j = i + 1; j < V.rows(); ++j) {
      const double d = (V.row(i) - V.row(j)).norm();
      ++count[size_t(std::clamp(int(d * 0.5 * bins), 0, bins - 1))];
    }
  const double pairs = 0.5 * double(V.rows()) * double(V.rows() - 1);
  Eigen::RowVectorXd h(bins);
  for (int b = 0; b < bins; ++b) h(b) = double(count[size_t(b)]) / pairs;
  return h;
}

Eigen::RowVectorXd box_extents(const MatrixX3d& V) {
  QLOSS_CHECK(V.rows() >= 1, "box_extents: no points");
  Eigen::RowVector3d e = V.colwise().maxCoeff() - V.colwise().minCoeff();
  std::sort(e.data(), e.data() + 3, [](double a, double b) { return a > b; });
  return e;
}

namespace {

// Rows of X picked by `rows`.
Eigen::MatrixXd pick(const Eigen::MatrixXd& X, const std::vector<int64_t>& rows) {
  Eigen::MatrixXd out(Eigen::Index(rows.size()), X.cols());
  for (size_t i = 0; i < rows.size(); ++i) out.row(Eigen::Index(i)) = X.row(Eigen::Index(rows[i]));
  return out;
}

std::vector<std::string> pick(const std::vector<std::string>& v, const std::vector<int64_t>& rows) {
  std::vector<std::string> out;
  for (int64_t r : rows) out.push_back(v[size_t(r)]);
  return out;
}

DescriptorQuality measure(std::string name, const Eigen::MatrixXd& X, const Eigen::MatrixXd& copies,
                          const std::vector<std::string>& labels, const std::vector<int64_t>& train,
                          const std::vector<int64_t>& test) {
  DescriptorQuality d;
  d.name = std::move(name);
  d.dims = X.cols();
  d.scores = retrieval_scores(pick(X, train), pick(labels, train), pick(X, test), pick(labels, test));
  d.copy_nearest = copy_nearest_rate(X, copies, test);
  return d;
}

}  // namespace

QualityReport measure_quality(AutoEncoder& model, const Embedding& e, uint64_t seed) {
  const int64_t S = e.latent.rows();
  std::vector<int64_t> train, test;
  for (int64_t s = 0; s < S; ++s) (e.splits[size_t(s)] == "train" ? train : test).push_back(s);
  if (train.empty() || test.empty())
    throw UsageError("the quality report needs train and test shapes; the embedding has " + std::to_string(train.size()) +
                     " train and " + std::to_string(test.size()) + " test shapes");
  Eigen::MatrixXd d2, box;
  Eigen::MatrixXd d2_copy(Eigen::Index(test.size()), 32), box_copy(Eigen::Index(test.size()), 3);
  std::vector<Sample> copies;
  for (int64_t s = 0; s < S; ++s) {
    const Sample sample = load_sample(sample_path(e.data, e.names[size_t(s)]));
    const Eigen::RowVectorXd h = d2_histogram(sample.V), b = box_extents(sample.V);
    if (s == 0) d2.resize(S, h.size()), box.resize(S, b.size());
    d2.row(s) = h;
    box.row(s) = b;
    if (e.splits[size_t(s)] != "test") continue;
    Rng rng(seed, fnv1a64(sample.name));
    Sample copy = sample;
    copy.V = augment_vertices(sample.V, Variant{s, true, true}, rng);
    d2_copy.row(Eigen::Index(copies.size())) = d2_histogram(copy.V);
    box_copy.row(Eigen::Index(copies.size())) = box_extents(copy.V);
    copies.push_back(std::move(copy));
  }
  const Embedding copy_latent = embed_samples(model, copies, std::vector<std::string>(copies.size(), "test"));
  QualityReport r;
  r.label_kind = e.label_kind;
  r.train = int64_t(train.size());
  r.test = int64_t(test.size());
  std::map<std::string, int64_t> train_count;
  for (int64_t t : train) ++train_count[e.labels[size_t(t)]];
  r.labels = int64_t(std::set<std::string>(e.labels.begin(), e.labels.end()).size());
  for (int64_t t : test) r.chance += double(train_count[e.labels[size_t(t)]]) / double(train.size());
  r.chance /= double(test.size());
  r.rows.push_back(measure("latent (this model)", e.latent.cast<double>(), copy_latent.latent.cast<double>(), e.labels,
                           train, test));
  r.rows.push_back(measure("D2 histogram of the input points", d2, d2_copy, e.labels, train, test));
  r.rows.push_back(measure("sorted bounding-box extents", box, box_copy, e.labels, train, test));
  return r;
}

std::string quality_markdown(const QualityReport& r, const std::string& title) {
  char buf[256];
  std::string md = "# " + title + "\n\n";
  std::snprintf(buf, sizeof buf,
                "Labels: %s (%lld distinct). Queries: the %lld test shapes, each searched among the %lld train "
                "shapes (L2 nearest neighbours).\n\n",
                r.label_kind.c_str(), (long long)r.labels, (long long)r.test, (long long)r.train);
  md += buf;
  md += "| descriptor | dims | 1-NN accuracy | 5-NN accuracy | precision@5 | copy nearest |\n";
  md += "|---|---|---|---|---|---|\n";
  for (const DescriptorQuality& d : r.rows) {
    std::snprintf(buf, sizeof buf, "| %s | %lld | %.3f | %.3f | %.3f | %.3f |\n", d.name.c_str(), (long long)d.dims,
                  d.scores.knn1, d.scores.knn5, d.scores.precision5, d.copy_nearest);
    md += buf;
  }
  std::snprintf(buf, sizeof buf, "| chance (a random train shape) | - | %.3f | - | %.3f | - |\n\n", r.chance, r.chance);
  md += buf;
  md +=
      "- k-NN accuracy: the fraction of test shapes whose label is the majority label of their k nearest train\n"
      "  shapes (a tie goes to the label whose nearest member comes first).\n"
      "- precision@5: the mean fraction of a test shape's 5 nearest train shapes that share its label.\n"
      "- copy nearest: each test shape rotated and scaled as the training augmentation does (tools/train/augment.h:\n"
      "  one axis scaled by U(0.5, 1.5), a rotation of at most 18 degrees), renormalised; the fraction of test\n"
      "  shapes whose copy is nearer to them than any other shape of the dataset is.\n"
      "- D2 histogram: all pairwise distances of the input vertices in 32 bins over [0, 2] (Osada et al. 2002).\n"
      "- chance: the expected 1-NN accuracy and precision@5 of train shapes picked at random (the fraction\n"
      "  of the train split that shares the query's label, averaged over the queries).\n"
      "- Distances are L2 on the raw descriptors; ties go to the lower row.\n";
  return md;
}

}  // namespace qloss
