// embedding_quality.h: how much of a part's kind the embedding holds, measured against trivial
// descriptors so the numbers mean something (`qloss embed --report`).
//
// Queries are the test split's shapes, searched among the train split's (L2 distance, ties to the
// lower row; embedding.h's nearest_rows):
//   k-NN accuracy (k = 1, 5)  the fraction of queries whose label the majority of their k nearest
//                             train shapes carries (a tie between labels goes to the one whose
//                             nearest member comes first)
//   precision@5               the mean fraction of each query's 5 nearest train shapes that share
//                             its label (retrieval by kind)
//   copy nearest              each test shape and a copy of it rotated and scaled as the paper's
//                             training augmentation does (augment.h, both transforms): the fraction
//                             of test shapes whose copy is nearer to them than every other shape
//                             of the dataset (train and test) is
// Descriptors: the latent; the D2 shape distribution of the input points (Osada et al., "Shape
// distributions", ACM TOG 2002: the histogram of all pairwise vertex distances, 32 bins over the
// unit sphere's [0, 2], as fractions of the pairs); the bounding box's three extents, sorted
// descending. Chance: train shapes picked at random (the expected 1-NN accuracy and precision@5).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "nn/autoencoder.h"
#include "tools/embedding/embedding.h"

namespace qloss {

struct RetrievalScores {
  double knn1 = 0, knn5 = 0, precision5 = 0;
};

// Inputs: train (T by D) and test (Q by D) descriptors with a label per row. T >= 1.
RetrievalScores retrieval_scores(const Eigen::MatrixXd& train, const std::vector<std::string>& train_labels,
                                 const Eigen::MatrixXd& test, const std::vector<std::string>& test_labels);

// The fraction of copies c (C by D, copy i of shape rows[i] of X, X S by D) nearer to their shape
// than every other row of X is (strictly).
double copy_nearest_rate(const Eigen::MatrixXd& X, const Eigen::MatrixXd& copies, const std::vector<int64_t>& rows);

Eigen::RowVectorXd d2_histogram(const MatrixX3d& V, int bins = 32);  // V #V by 3 (>= 2 rows) in the unit sphere
Eigen::RowVectorXd box_extents(const MatrixX3d& V);                  // 3 values, largest first

struct DescriptorQuality {
  std::string name;
  int64_t dims = 0;
  RetrievalScores scores;
  double copy_nearest = 0;
};

struct QualityReport {
  std::string label_kind;
  int64_t train = 0, test = 0, labels = 0;
  std::vector<DescriptorQuality> rows;  // latent, D2 histogram, box extents
  double chance = 0;                    // mean over queries of the train fraction sharing their label
};

// Measures the embedding e of dataset e.data (both splits, as embed_dataset(..., "all") gives it),
// reloading its samples for the baselines and encoding the augmented copies with model. The copies'
// transforms come from Rng(seed, fnv1a64(name)). Throws UsageError without train or test shapes.
QualityReport measure_quality(AutoEncoder& model, const Embedding& e, uint64_t seed);

// The report as Markdown: a table of the three descriptors and chance, and how each figure is made.
std::string quality_markdown(const QualityReport& r, const std::string& title);

}  // namespace qloss
