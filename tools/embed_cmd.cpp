// embed_cmd.cpp: `qloss embed` (a dataset's latents to a file, and how well they hold the part
// kind) and `qloss nearest` (the shapes nearest to a query in latent space).
#include <cstdio>
#include <filesystem>

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/render/comparison.h"
#include "tools/embedding/embedding.h"
#include "tools/embedding/embedding_quality.h"
#include "tools/render/png.h"
#include "tools/train/trained_model.h"

namespace qloss {

namespace fs = std::filesystem;

static const char* kEmbedUsage =
    "usage: qloss embed RUN_DIR|CHECKPOINT [--data DIR] [--split all|train|test] --out FILE [--report] [--seed S]\n"
    "                   [--threads T]";

static const char* kEmbedHelp =
    "Write the latent of every sample of a dataset: the embedding the paper learns.\n\n%s\n\n"
    "  RUN_DIR|CHECKPOINT  a run folder (its last.safetensors), a model folder (qloss export) or a checkpoint\n"
    "  --data DIR          the dataset (default: the one the run was trained on)\n"
    "  --split S           all (default: train then test), train or test\n"
    "  --out FILE          the embedding, e.g. emb.safetensors; emb.csv beside it holds the same rows\n"
    "  --report            also measure the embedding (needs --split all; writes emb.report.md and prints\n"
    "                      it): k-NN classification of the label (k = 1 and 5, test shapes against train\n"
    "                      shapes), precision@5 of retrieval by label, and the fraction of test shapes whose\n"
    "                      rotated and scaled copy (the training augmentation) is nearer to them than any\n"
    "                      other shape; the same for two trivial descriptors (the D2 histogram of the input\n"
    "                      points and the sorted bounding-box extents) and chance\n"
    "  --seed S            the copies' random transforms (default 1)\n\n"
    "A latent is the model's eval-mode encoding (after the encoder's Linear, BatchNorm and ReLU): exactly\n"
    "what the decoder sees. The file is safetensors: \"latent\" F32 (S, L), \"label\" I64 (S) indexing the\n"
    "metadata \"labels\"; metadata \"names\" and \"splits\" list the rows (newline-joined). A label is the part\n"
    "kind of a generated part (qloss prep --synthetic), else the folder of the source mesh. Same run and\n"
    "data, same bytes; every file is written atomically.\n";

static const char* kNearestUsage =
    "usage: qloss nearest RUN_DIR|CHECKPOINT QUERY [--data DIR | --embeddings FILE] [--k K] [--out PNG] [--threads T]";

static const char* kNearestHelp =
    "The shapes nearest to a query in the model's latent space (L2).\n\n%s\n\n"
    "  QUERY             a prepared sample (.safetensors) or a mesh file (.obj, .ply, .off, .stl), prepared on\n"
    "                    the fly as qloss prep does: cleaned, its largest component resampled to the run's\n"
    "                    vertex count and normalised into the unit sphere\n"
    "  --data DIR        the shapes to search, embedded now (default: the run's dataset, both splits)\n"
    "  --embeddings FILE the shapes to search, from qloss embed (their meshes come from its dataset)\n"
    "  --k K             how many (default 5)\n"
    "  --out PNG         the query and its neighbours drawn from three views (as qloss render), each row\n"
    "                    titled with its rank, distance and label\n\n"
    "A query that is a sample of the searched set is left out of its own neighbours (by name).\n";

// --threads, then no flag left over (an unknown flag is reported before a missing argument).
static void finish_flags(Args& a) {
  set_num_threads(int(a.integer("threads", num_threads(), 1, 1024)));
  a.finish();
}

static void create_parent(const std::string& path) {
  std::error_code err;
  if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path(), err);
  if (err) throw Error(path + ": cannot create its folder: " + err.message());
}

static int embed_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kEmbedHelp, kEmbedUsage);
    return 0;
  }
  std::string data = a.text("data", "");
  const std::string split = a.text("split", "all"), out = a.text("out", "");
  const bool report = a.flag("report");
  const uint64_t seed = uint64_t(a.integer("seed", 1, 0, INT64_MAX));
  const std::vector<std::string> args = a.positional();
  finish_flags(a);
  if (args.size() != 1) throw UsageError("give one run folder or checkpoint");
  if (split != "all" && split != "train" && split != "test") throw UsageError("--split must be all, train or test");
  if (out.empty()) throw UsageError("--out FILE is required");
  if (report && split != "all") throw UsageError("--report needs --split all (test shapes against train shapes)");
  TrainedModel t = load_trained(args[0]);
  if (data.empty()) data = t.config.data;
  Embedding e = embed_dataset(*t.model, data, split, true);
  e.checkpoint = t.checkpoint;
  create_parent(out);
  save_embedding(out, e);
  std::printf("%s\n%s\n", out.c_str(), embedding_csv_path(out).c_str());
  if (report) {
    const QualityReport r = measure_quality(*t.model, e, seed);
    const std::string md = quality_markdown(r, "Embedding quality: " + t.checkpoint + " on " + data);
    const std::string path = fs::path(out).replace_extension(".report.md").string();
    write_file_atomically(path, md);
    std::printf("%s\n\n%s", path.c_str(), md.c_str());
  }
  return 0;
}

static GridRow shape_row(std::string label, const Sample& s, Rgb colour) { return {std::move(label), s.V, s.F, colour, {}}; }

static int nearest_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kNearestHelp, kNearestUsage);
    return 0;
  }
  std::string data = a.text("data", "");
  const std::string embeddings = a.text("embeddings", ""), out = a.text("out", "");
  const int64_t k = a.integer("k", 5, 1, 1000);
  finish_flags(a);
  if (a.positional().size() != 2) throw UsageError("give a run folder or checkpoint and one query");
  if (!data.empty() && !embeddings.empty()) throw UsageError("give --data DIR or --embeddings FILE, not both");
  TrainedModel t = load_trained(a.positional()[0]);
  const std::string query_path = a.positional()[1];
  Embedding e;
  if (!embeddings.empty()) {
    e = load_embedding(embeddings);
    if (e.latent.cols() != t.config.model.latent)
      throw Error(embeddings + ": latents of " + std::to_string(e.latent.cols()) + " values, the model's are " +
                  std::to_string(t.config.model.latent) + " (embed with this run: qloss embed)");
    if (e.checkpoint != t.checkpoint)
      std::fprintf(stderr, "qloss nearest: note: %s was made with %s, the query is encoded with %s\n",
                   embeddings.c_str(), e.checkpoint.c_str(), t.checkpoint.c_str());
  } else {
    e = embed_dataset(*t.model, data.empty() ? t.config.data : data, "all", false);
  }
  const Sample query = load_query(query_path, run_vertex_count(e.data, int(t.config.model.points)));
  check_vertices_for_k(query_path, query.V.rows(), t.config.model.k);
  const std::vector<float> z = encode_shape(*t.model, query.V);
  int64_t skip = -1;
  if (fs::path(query_path).extension() == ".safetensors")
    for (size_t i = 0; i < e.names.size() && skip < 0; ++i)
      if (e.names[i] == query.name) skip = int64_t(i);
  const std::vector<Neighbour> near = nearest_rows(
      e.latent.cast<double>(), Eigen::Map<const Eigen::RowVectorXf>(z.data(), Eigen::Index(z.size())).cast<double>(), k, skip);
  bool is_part = false;
  const std::string query_label = sample_label(query, is_part);
  std::printf("query %s (%s)%s\nrank  distance  name  %s\n", query.name.c_str(), query_label.c_str(),
              skip >= 0 ? ", itself left out" : "", e.label_kind.c_str());
  for (size_t i = 0; i < near.size(); ++i)
    std::printf("%4zu  %8.4f  %s  %s\n", i + 1, near[i].distance, e.names[size_t(near[i].row)].c_str(),
                e.labels[size_t(near[i].row)].c_str());
  if (out.empty()) return 0;
  std::vector<GridRow> rows{shape_row("query " + query_label, query, {230, 150, 90})};
  char label[64];
  for (size_t i = 0; i < near.size(); ++i) {
    const std::string& name = e.names[size_t(near[i].row)];
    std::snprintf(label, sizeof label, "#%zu d=%.3f ", i + 1, near[i].distance);  // names are long: stdout has them
    rows.push_back(shape_row(label + e.labels[size_t(near[i].row)], load_sample(sample_path(e.data, name)), {176, 196, 222}));
  }
  create_parent(out);
  const Image image = render_grid(rows, standard_views(), "nearest in latent space to " + query.name);
  write_png(out, image);
  std::printf("wrote %s (%d x %d)\n", out.c_str(), image.width, image.height);
  return 0;
}

const Command kEmbedCommand{"embed", kEmbedUsage, "write every sample's latent (safetensors + CSV); --report measures it",
                            embed_command};
const Command kNearestCommand{"nearest", kNearestUsage, "the shapes nearest to a query in latent space",
                              nearest_command};

}  // namespace qloss
