// eval_cmd.cpp: `qloss eval` and `qloss reconstruct`.
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "core/error.h"
#include "core/parallel.h"
#include "geometry/read_mesh.h"
#include "geometry/write_obj.h"
#include "geometry/write_ply.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/train/evaluate.h"
#include "tools/render/image.h"
#include "tools/prep/prep_pipeline.h"
#include "tools/prep/sample_annotation.h"
#include "tools/train/progress.h"

namespace qloss {

namespace fs = std::filesystem;

static const char* kEvalUsage = "usage: qloss eval RUN_DIR|CHECKPOINT [--data DIR] [--split test|train|all] [--annotated]\n"
    "                  [--out DIR] [--threads T] [--sharp-angle DEG] [--kernels plain|fast]";

static const char* kEvalHelp =
    "Evaluate a trained model with the paper's metrics.\n\n%s\n\n"
    "  RUN_DIR|CHECKPOINT  a run folder of qloss train (its last.safetensors, the final model), a model\n"
    "                      folder (qloss export) or a checkpoint file in one (its config.json gives the model)\n"
    "  --data DIR          the dataset (default: the one the run was trained on)\n"
    "  --split S           test (default), train, or all (train then test)\n"
    "  --annotated         only the shapes with an ABC features file beside their source (below)\n"
    "  --out DIR           where eval.csv and eval.md go (default RUN_DIR/eval_<split>, with\n"
    "                      --annotated RUN_DIR/eval_<split>_annotated)\n"
    "  --sharp-angle DEG   the dihedral angle from which an input edge is sharp (default 30)\n"
    "  --kernels K         fast (default) or plain: the tier that runs the model (qloss train --help)\n\n"
    "Per shape: Chamfer distance x10^3, Metro error x10 (Hausdorff distance to the AtlasNet patch\n"
    "meshes), F-score at 1%% of the bounding diagonal, normal consistency and the quadric loss; the\n"
    "summary gives median and max of the first two as the paper's Table 1. Then the sharp features,\n"
    "which Chamfer and Metro hardly see: the input's sharp edges (dihedral angle >= DEG, plus\n"
    "boundary and non-manifold edges) sampled every 0.5%% of the diagonal, and its corners (3 or more\n"
    "sharp edges); edge and corner recall at 1%% and 2%% of the diagonal (the fraction with a\n"
    "reconstructed point that near), and the mean and max distance from edge samples to the nearest\n"
    "reconstructed point. A shape without sharp edges or corners has nan there, and the summary rows\n"
    "say over how many shapes they are taken. eval.md states every convention.\n\n"
    "ABC annotations: when a shape's source mesh (the sample's metadata) has ABC's features file beside\n"
    "it (X_trimesh_NNN.obj -> X_features_NNN.yml, else X.obj -> X.yml), its sharp curves, checked to be\n"
    "edges of that mesh and mapped into the shape's frame, are sampled the same way: eval.csv's last\n"
    "columns give the recall of those samples at 1%% and 2%%, their mean distance, the fraction of them\n"
    "within 1%% of a detected-edge sample and the fraction of detected-edge samples within 1%% of them\n"
    "(empty cells without an annotation), and eval.md a section on them. A features file that does not\n"
    "fit (another mesh's numbering, a parse error) is named on stderr and in eval.md, and not used.\n";

static const char* kReconUsage =
    "usage: qloss reconstruct RUN_DIR|CHECKPOINT SAMPLE|MESH... --out DIR [--components largest|all] "
    "[--vertices V] [--min-vertices N]\n"
    "                         [--kernels plain|fast]";

static const char* kReconHelp =
    "Write a trained model's reconstructions, to open in MeshLab.\n\n%s\n\n"
    "  SAMPLE      a prepared sample (DIR/samples/NAME.safetensors, from qloss prep), used as it is\n"
    "  MESH        any mesh file qloss prep reads (.obj, .ply, .off, .stl), prepared on the fly as qloss\n"
    "              prep does: cleaned, split into connected components, resampled to V vertices and\n"
    "              normalised into the unit sphere; the component c of FILE.ext is named FILE_c<c>\n"
    "  --out DIR   for each NAME: NAME_input.ply (the normalised input mesh), NAME_points.ply (the\n"
    "              reconstructed points, coloured by patch) and NAME_patches.obj (each AtlasNet patch's\n"
    "              uv grid triangulated)\n"
    "  --components largest|all\n"
    "              of a MESH: the component of largest area (default; the first of equals), or\n"
    "              every component qloss prep would keep (the others are listed on stderr)\n"
    "  --vertices V     of a MESH: vertices to resample to (default: the vertex count of the run's\n"
    "                   training samples when its data folder is there, else the model's point count)\n"
    "  --min-vertices N with --components all: skip components with fewer vertices (default 100, as prep)\n"
    "  --kernels K      fast (default) or plain: the tier that runs the model (qloss train --help)\n"
    "\nA mesh without faces, or whose components are all degenerate (fewer than 4 vertices, zero area),\n"
    "fails (exit 1) before anything is written.\n";

// The shapes of a split ("all": train, then test), checked as qloss train checks them, and each
// one's place in its own split list (its evaluation seed, so a test shape gets the same surface
// samples with --split test and --split all).
static std::vector<Sample> split_shapes(const std::string& data, const std::string& split, std::vector<uint64_t>& place) {
  std::vector<Sample> shapes;
  for (const std::string s : {"train", "test"}) {
    if (split != "all" && split != s) continue;
    check_dataset_readable(data, s);
    std::vector<Sample> some = load_split(data, s, shapes.empty() ? 0 : shapes[0].V.rows());
    for (size_t i = 0; i < some.size(); ++i) {
      shapes.push_back(std::move(some[i]));
      place.push_back(uint64_t(i));
    }
  }
  if (shapes.empty()) throw UsageError(data + ": the " + split + " split lists no samples");
  return shapes;
}

static int eval_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kEvalHelp, kEvalUsage);
    return 0;
  }
  const std::string split = a.text("split", "test");
  if (split != "test" && split != "train" && split != "all") throw UsageError("--split must be test, train or all");
  const bool only_annotated = a.flag("annotated");
  std::string data = a.text("data", ""), out = a.text("out", "");
  EvalOptions options;
  options.sharp_angle_deg = a.real("sharp-angle", options.sharp_angle_deg, 0.01, 180.0);
  set_num_threads(int(a.integer("threads", num_threads(), 1, 1024)));
  set_kernels(kernels_flag(a));
  a.finish();
  if (a.positional().size() != 1) throw UsageError("give one run folder or checkpoint");
  const std::string target = a.positional()[0];
  TrainedModel t = load_trained(target);
  if (data.empty()) data = t.config.data;
  const fs::path run = fs::is_directory(target) ? fs::path(target) : fs::path(target).parent_path();
  if (out.empty()) out = (run / ("eval_" + split + (only_annotated ? "_annotated" : ""))).string();
  std::vector<uint64_t> place;
  const std::vector<Sample> shapes = split_shapes(data, split, place);
  check_vertices_for_k(data, shapes[0].V.rows(), t.config.model.k);
  std::vector<std::optional<SampleAnnotation>> annotations(shapes.size());
  std::vector<std::string> notes(shapes.size());  // why a features file was not used
  for (size_t i = 0; i < shapes.size(); ++i) {
    annotations[i] = sample_annotation(shapes[i], notes[i]);
    if (!notes[i].empty()) std::fprintf(stderr, "%s\n", notes[i].c_str());
    if (annotations[i])
      std::fprintf(stderr, "%s: annotated by %s (%lld sharp segments)\n", shapes[i].name.c_str(),
                   annotations[i]->file.c_str(), (long long)annotations[i]->curves.E.rows());
  }
  std::vector<size_t> chosen;  // the shapes to evaluate, in split order
  for (size_t i = 0; i < shapes.size(); ++i)
    if (!only_annotated || annotations[i] || !notes[i].empty()) chosen.push_back(i);
  if (chosen.empty()) fail(data, ": no shape of the ", split, " split has an ABC features file beside its source");
  std::vector<ShapeMetrics> rows;
  Progress bar(int64_t(chosen.size()), "shapes");
  for (size_t i : chosen) {
    options.seed = place[i];  // the shape's place in its split, with --annotated too
    const SharpCurves* curves = annotations[i] ? &annotations[i]->curves : nullptr;
    rows.push_back(evaluate_shape(shapes[i], reconstruct(*t.model, shapes[i].V), options, curves));
    rows.back().annotation_note = notes[i];
    bar.update(int64_t(rows.size()), shapes[i].name);
  }
  bar.finish("evaluated " + t.checkpoint);
  write_evaluation(rows, out, "qloss eval: " + t.checkpoint + " on " + data + " (" + split + ")", options);
  std::printf("%s/eval.md\n%s/eval.csv\n", out.c_str(), out.c_str());
  return 0;
}

// The vertex count of the run's training samples (its data folder's first train sample), or the
// model's output point count when that folder is gone.
static int run_vertices(const TrainConfig& c) {
  std::ifstream list(fs::path(c.data) / "train.txt");
  std::string name;
  if (list >> name) try {
      return int(load_sample(sample_path(c.data, name)).V.rows());
    } catch (const std::exception&) {
    }
  return int(c.model.points);
}

static bool is_sample_file(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".safetensors";
}

// The samples a MESH argument gives (see kReconHelp): its largest component, or each one prep keeps.
static std::vector<Sample> mesh_samples(const std::string& path, const PrepOptions& o, bool all) {
  MatrixX3d V;
  MatrixX3i F;
  read_mesh(path, V, F);
  std::vector<MatrixX3d> Vs;
  std::vector<MatrixX3i> Fs;
  mesh_components(V, F, Vs, Fs);
  QLOSS_CHECK(!Vs.empty(), path, ": no faces, nothing to reconstruct");
  const int best = largest_component(Vs, Fs);  // by area, as qloss nearest and interpolate take a query
  QLOSS_CHECK(all || best >= 0, path, ": every component is degenerate (fewer than 4 vertices or zero area)");
  const size_t largest = size_t(std::max(best, 0));
  const std::string stem = fs::path(path).stem().string();
  std::vector<Sample> out;
  for (size_t c = 0; c < Vs.size(); ++c) {
    if (!all && c != largest) continue;
    const std::string name = stem + "_c" + std::to_string(c), reason = drop_reason(Vs[c], Fs[c], all ? o.min_vertices : 0);
    QLOSS_CHECK(all || reason.empty(), path, ": its largest component (", c, ") cannot be reconstructed: ", reason);
    if (!reason.empty()) {
      std::fprintf(stderr, "skipped %s: %s\n", name.c_str(), reason.c_str());
      continue;
    }
    double hausdorff = 0.0;
    out.push_back(component_sample(Vs[c], Fs[c], path, int(c), name, o, hausdorff));
  }
  QLOSS_CHECK(!out.empty(), path, ": no component with at least ", o.min_vertices, " vertices (see --min-vertices)");
  return out;
}

static int reconstruct_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kReconHelp, kReconUsage);
    return 0;
  }
  const std::string out = a.text("out", "");
  const std::string components = a.text("components", "largest");
  if (components != "largest" && components != "all") throw UsageError("--components must be largest or all");
  const bool given_vertices = a.has("vertices");
  PrepOptions o;
  o.vertices = int(a.integer("vertices", o.vertices, 4, 1 << 24));
  o.min_vertices = int(a.integer("min-vertices", o.min_vertices, 0, 1 << 30));
  set_kernels(kernels_flag(a));
  a.finish();
  const std::vector<std::string> args = a.positional();
  if (args.size() < 2) throw UsageError("give a run folder or checkpoint and at least one sample or mesh");
  if (out.empty()) throw UsageError("--out DIR is required");
  TrainedModel t = load_trained(args[0]);
  if (!given_vertices) o.vertices = run_vertices(t.config);
  std::vector<Sample> samples;  // all prepared and checked before anything is written
  for (size_t i = 1; i < args.size(); ++i) {
    std::vector<Sample> some =
        is_sample_file(args[i]) ? std::vector<Sample>{load_sample(args[i])} : mesh_samples(args[i], o, components == "all");
    for (Sample& s : some) {
      check_vertices_for_k(args[i], s.V.rows(), t.config.model.k);
      samples.push_back(std::move(s));
    }
  }
  fs::create_directories(out);
  for (const Sample& s : samples) {
    const Reconstruction r = reconstruct(*t.model, s.V);
    MatrixX3u8 colour(r.points.rows(), 3);  // the patch colours of qloss render's pictures
    for (Eigen::Index p = 0; p < r.points.rows(); ++p) {
      const Rgb c = patch_colour(r.patch(p));
      colour.row(p) << c.r, c.g, c.b;
    }
    const std::string base = (fs::path(out) / s.name).string();
    write_ply(base + "_input.ply", s.V, s.F);
    write_point_cloud_ply(base + "_points.ply", r.points, nullptr, &colour);
    write_obj(base + "_patches.obj", r.patch_V, r.patch_F);
    std::printf("%s_input.ply\n%s_points.ply\n%s_patches.obj\n", base.c_str(), base.c_str(), base.c_str());
  }
  return 0;
}

const Command kEvalCommand{"eval", kEvalUsage, "the paper's metrics (Chamfer x10^3, Metro x10, ...) on a split", eval_command};
const Command kReconstructCommand{"reconstruct", kReconUsage, "write reconstructions as PLY / OBJ", reconstruct_command};

}  // namespace qloss
