// embedding.h: what a trained model makes of shapes in latent space — the embedding of a dataset,
// its file, nearest neighbours and a 2-D PCA projection.
//
// The embedding of a shape is its eval-mode latent z (AutoEncoder::encode: after the encoder's
// Linear, the BatchNorm with its running statistics, and the ReLU), exactly what the decoder sees.
// S shapes, L = the model's latent size; shapes are encoded one at a time, so a shape's latent is
// the same whatever else is embedded with it.
//
// File FILE.safetensors (core/io/safetensors.h: checksummed, written atomically):
//   "latent"  F32 (S, L)  row s is sample s's latent
//   "label"   I64 (S)     sample s's label, as an index into the metadata "labels"
// metadata "format" = "qloss-embedding-1"; "names", "splits" (train or test) and "labels" are
// newline-joined lists: the S sample names in row order, their S splits, and the distinct labels
// (sorted); "label_kind" says what the labels are; "checkpoint" and "data" where it came from.
// A label is the part kind for a generated part (its source is a recipe line, geometry/parts/parts.h)
// and the source file's folder name for a real mesh. FILE.csv beside it holds the same rows:
// name,split,label,z0,...,z{L-1} (floats in %.9g, which round-trip float32 exactly).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "nn/autoencoder.h"
#include "tools/train/sample.h"

namespace qloss {

using LatentMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Embedding {
  std::vector<std::string> names, splits, labels;  // S each
  LatentMatrix latent;                             // S by L
  std::string label_kind;  // "part kind", "source folder" or "part kind or source folder"
  std::string checkpoint, data;
};

// The part kind when s.metadata["source"] is a recipe line ("kind=flange seed=..."), else the
// name of the source file's folder ("(none)" when the sample records no source). is_part says
// which.
std::string sample_label(const Sample& s, bool& is_part);

// Every sample of dir's split ("all": train.txt then test.txt; "train"; "test"), encoded by model
// (in eval mode). Throws UsageError when the split lists no samples.
Embedding embed_dataset(AutoEncoder& model, const std::string& dir, const std::string& split, bool progress);

// The embedding of the given samples (splits: one per sample); progress: a bar on stderr.
Embedding embed_samples(AutoEncoder& model, const std::vector<Sample>& samples, const std::vector<std::string>& splits,
                        bool progress = false);

// path with its extension replaced by ".csv".
std::string embedding_csv_path(const std::string& path);
void save_embedding(const std::string& path, const Embedding& e);  // path and embedding_csv_path(path)
Embedding load_embedding(const std::string& path);  // checks the format, shapes and lists

struct Neighbour {
  int64_t row;      // into the searched matrix
  double distance;  // L2, accumulated in double
};

// The k rows of X (S by L) nearest to q (L) in L2, nearest first, ties to the lower row; the row
// `skip` (-1: none) is left out. Fewer than k when X has fewer rows.
std::vector<Neighbour> nearest_rows(const Eigen::MatrixXd& X, const Eigen::RowVectorXd& q, int64_t k, int64_t skip = -1);

// The S by 2 projection of X (S by L, S >= 2) on its two principal components (the eigenvectors of
// the covariance with the largest eigenvalues, Eigen's SelfAdjointEigenSolver), centred. Each
// component's sign is fixed so that its entry of largest magnitude (the lowest such index) is
// positive. explained: the fraction of the total variance along each.
Eigen::MatrixX2d pca_2d(const Eigen::MatrixXd& X, Eigen::Vector2d& explained);

// The latent at t in [0, 1] on the way from a to b (L each): the straight line (1 - t) a + t b, or
// (sphere) the great circle between a / |a| and b / |b| — slerp: (sin((1 - t) w) a / |a| +
// sin(t w) b / |b|) / sin w, w the angle between them; a / |a| when w is 0 — scaled to the
// interpolated norm (1 - t) |a| + t |b|. Computed in double; sphere needs non-zero a and b.
std::vector<float> latent_between(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double t, bool sphere);

// A query shape for `qloss nearest` / `interpolate`: a prepared sample (.safetensors, loaded as it
// is) or any mesh file (read_mesh), prepared on the fly with `vertices` vertices (prep_pipeline.h's
// prepare_mesh).
Sample load_query(const std::string& path, int vertices);

// The vertex count of the samples a run was trained on (the first sample of its dataset's train
// split), or `fallback` when that dataset is not there.
int run_vertex_count(const std::string& data, int fallback);

}  // namespace qloss
