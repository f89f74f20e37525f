// render_cmd.cpp: `qloss render` — pictures of training curves and of reconstructions.
//
//   qloss render --curves RUN_DIR/metrics.csv --out curves.png       (loss_curves.h)
//   qloss render --mesh MESH [--points RECON.ply] [--patches PATCHES.obj] --out compare.png
//                                                                      (comparison.h)
//   qloss render --mesh MESH --points RECON.ply --sharp --out sharp.png  (sharp_picture.h)
//   qloss render --embedding EMB.safetensors --out map.png             (embedding_map.h)
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "geometry/normalize_unit_sphere.h"
#include "geometry/read_mesh.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/render/comparison.h"
#include "tools/embedding/embedding_map.h"
#include "tools/render/loss_curves.h"
#include "tools/render/png.h"
#include "tools/train/sample.h"
#include "tools/render/sharp_picture.h"

namespace qloss {

namespace fs = std::filesystem;

static const char* kRenderUsage =
    "usage: qloss render --curves METRICS_CSV --out PNG\n"
    "       qloss render --mesh MESH [--points POINTS] [--patch-count K] [--patches PATCH_MESH] [--title T]\n"
    "                    [--no-normalize] --out PNG\n"
    "       qloss render --mesh MESH --points POINTS --sharp [--sharp-angle DEG] [--patch-count K] [--title T]\n"
    "                    [--no-normalize] --out PNG\n"
    "       qloss render --embedding FILE [--title T] --out PNG";

static const char* kRenderHelp =
    "Draw pictures (PNG) of a training run or of a reconstruction.\n\n%s\n\n"
    "Training curves:\n"
    "  --curves FILE     a run's metrics.csv (qloss train writes RUN_DIR/metrics.csv): train (solid)\n"
    "                    and test (dashed) loss per term against epoch, log-scale y axis\n\n"
    "Comparison (a grid: columns are views from front-right-above, back-left-below and the side\n"
    "(+x), y up; rows are the input mesh shaded, its vertices as points, then the reconstruction\n"
    "and the patch meshes when given):\n"
    "  --mesh FILE       the input mesh: .obj, .ply, .off, .stl, or a prepared sample .safetensors\n"
    "  --points FILE     reconstructed points: a PLY point cloud (as qloss writes them) or any mesh\n"
    "                    file, whose vertices are taken\n"
    "  --patch-count K   colour the points as K AtlasNet patches of consecutive points, in the order\n"
    "                    the decoder emits them (the number of points must be a multiple of K)\n"
    "  --patches FILE    AtlasNet patch meshes in one file; each connected component is drawn in its\n"
    "                    own colour (the same colours as --patch-count when written in patch order)\n"
    "  --title T         the picture's title (default: the mesh's file name)\n"
    "  --no-normalize    draw everything as given. By default the mesh is moved into the unit sphere\n"
    "                    as qloss prep does (bounding-box centre to the origin, farthest vertex at\n"
    "                    radius 1) and the same move is applied to --points and --patches, so files\n"
    "                    in the mesh's frame line up (a prepared sample stays as it is). The views\n"
    "                    frame the unit sphere.\n\n"
    "Sharp edges (--sharp, with --points): rows are the input mesh, the samples along its sharp edges\n"
    "(as qloss eval takes them: every 0.5%% of the bounding-box diagonal) in green where a\n"
    "reconstructed point lies within 1%% of the diagonal and in red where none does, then the points:\n"
    "  --sharp           draw this picture instead of the comparison\n"
    "  --sharp-angle DEG the dihedral angle from which an edge is sharp (default 30); boundary and\n"
    "                    non-manifold edges are sharp too\n\n"
    "Embedding map:\n"
    "  --embedding FILE  latents from qloss embed, projected on their two principal components (same\n"
    "                    scale on both axes), coloured by label (part kind, or source folder), test split\n"
    "                    ringed; --title T replaces the default title\n\n"
    "  --out PNG         the picture to write (its folder is created; written atomically)\n";

// Positions (and triangles) of a mesh file or a prepared sample.
static void read_shape(const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  if (fs::path(path).extension() == ".safetensors") {
    Sample s = load_sample(path);
    V = std::move(s.V);
    F = std::move(s.F);
  } else {
    read_mesh(path, V, F);
  }
  QLOSS_CHECK(V.rows() > 0, path, ": no vertices to draw");
}

static void to_frame(const UnitSphere& u, MatrixX3d& P) {
  P = (P.rowwise() - u.centre) / u.scale;
}

static Image comparison_from_files(Args& a, const std::string& mesh) {
  Comparison c;
  const std::string points = a.text("points", ""), patches = a.text("patches", "");
  const int64_t patch_count = a.integer("patch-count", 0, 0, 1 << 20);
  c.title = a.text("title", fs::path(mesh).filename().string());
  const bool normalize = !a.flag("no-normalize");
  const bool sharp = a.flag("sharp");
  const double sharp_angle = a.real("sharp-angle", 30.0, 0.01, 180.0);
  a.finish();
  if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
  if (patch_count > 0 && points.empty()) throw UsageError("--patch-count needs --points");
  if (sharp && points.empty()) throw UsageError("--sharp needs --points");
  if (sharp && !patches.empty()) throw UsageError("--sharp draws no --patches");
  read_shape(mesh, c.V, c.F);
  if (c.F.rows() == 0) throw Error(mesh + ": expected a mesh with faces, found a point cloud");
  MatrixX3i unused;
  if (!points.empty()) read_shape(points, c.recon, unused);
  if (!patches.empty()) read_shape(patches, c.patch_V, c.patch_F);
  if (!patches.empty() && c.patch_F.rows() == 0)
    throw Error(patches + ": expected patch meshes with faces, found none");
  if (patch_count > 0) {  // equal blocks of consecutive points, as the decoder emits them
    if (c.recon.rows() % patch_count != 0)
      throw Error(points + " holds " + std::to_string(c.recon.rows()) + " points, not a multiple of --patch-count " +
                  std::to_string(patch_count));
    const int n = int(c.recon.rows()), per_patch = n / int(patch_count);
    c.recon_patch = Eigen::VectorXi::LinSpaced(n, 0, n - 1) / per_patch;
  }
  if (normalize) {
    const UnitSphere u = normalize_unit_sphere(c.V, c.V);
    if (c.recon.rows() > 0) to_frame(u, c.recon);
    if (c.patch_V.rows() > 0) to_frame(u, c.patch_V);
  }
  if (sharp)
    return render_sharp_recall(
        {.V = c.V, .F = c.F, .recon = c.recon, .recon_patch = c.recon_patch, .angle_deg = sharp_angle, .title = c.title});
  return render_comparison(c);
}

static int render_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kRenderHelp, kRenderUsage);
    return 0;
  }
  if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
  const std::string curves = a.text("curves", ""), mesh = a.text("mesh", ""), out = a.text("out", "");
  const std::string embedding = a.text("embedding", "");
  if (curves.empty() && mesh.empty() && embedding.empty()) a.finish();  // an unknown flag is the likelier mistake
  if (int(!curves.empty()) + int(!mesh.empty()) + int(!embedding.empty()) != 1)
    throw UsageError("give one of --curves METRICS_CSV or --mesh MESH or --embedding FILE");
  if (out.empty()) throw UsageError("--out PNG is required");
  Image image;
  if (!curves.empty()) {
    a.finish();
    image = render_loss_curves(read_metrics_csv(curves), curves);
  } else if (!embedding.empty()) {
    const std::string title = a.text("title", "");
    a.finish();
    const Embedding e = load_embedding(embedding);
    image = render_embedding_map(e, title.empty() ? "latents of " + fs::path(e.data).filename().string() + " (PCA)" : title);
  } else {
    image = comparison_from_files(a, mesh);
  }
  std::error_code err;
  if (fs::path(out).has_parent_path()) fs::create_directories(fs::path(out).parent_path(), err);
  if (err) throw Error(out + ": cannot create its folder: " + err.message());
  write_png(out, image);
  std::printf("wrote %s (%d x %d)\n", out.c_str(), image.width, image.height);
  return 0;
}

const Command kRenderCommand{"render", kRenderUsage,
                             "draw training curves, an input / reconstruction comparison or an embedding map (PNG)", render_command};

}  // namespace qloss
