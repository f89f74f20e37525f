// interpolate_cmd.cpp: `qloss interpolate` — shapes decoded from latents on the way from one shape
// to another (embedding.h's latent_between), written as qloss reconstruct writes them, and a strip.
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/parallel.h"
#include "geometry/write_obj.h"
#include "geometry/write_ply.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/render/comparison.h"
#include "tools/embedding/embedding.h"
#include "tools/render/font.h"
#include "tools/render/png.h"
#include "tools/train/trained_model.h"

namespace qloss {

namespace fs = std::filesystem;

static const char* kInterpUsage =
    "usage: qloss interpolate RUN_DIR|CHECKPOINT A B [--steps N] [--sphere] --out DIR [--threads T]";

static const char* kInterpHelp =
    "Decode the latents between two shapes: how the embedding moves from A to B.\n\n%s\n\n"
    "  A, B        prepared samples (.safetensors) or mesh files (.obj, .ply, .off, .stl: prepared on the fly\n"
    "              as qloss prep does, resampled to the run's vertex count)\n"
    "  --steps N   latents from A to B, both included (default 8, at least 2): t = i / (N - 1)\n"
    "  --sphere    along the great circle between the normalised latents, rescaled by the interpolated\n"
    "              norm (1 - t)|a| + t|b|; default: the straight line (1 - t) a + t b\n"
    "  --out DIR   for each step i: step_<i>_points.ply (the decoded points, coloured by patch) and\n"
    "              step_<i>_patches.obj (the AtlasNet patch meshes), as qloss reconstruct writes them; and\n"
    "              interpolation.png: A, every step's points (coloured by patch), B, from the front 3/4 view\n";

// write(tmp) then rename over path, so a reader never sees half a file.
template <class Write>
static void write_whole(const std::string& path, Write write) {
  const std::string tmp = path + ".tmp";
  write(tmp);
  std::error_code err;
  fs::rename(tmp, path, err);
  if (err) throw Error(path + ": cannot rename '" + tmp + "' over it: " + err.message());
}

static int interpolate_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kInterpHelp, kInterpUsage);
    return 0;
  }
  const int64_t steps = a.integer("steps", 8, 2, 1000);
  const bool sphere = a.flag("sphere");
  const std::string out = a.text("out", "");
  set_num_threads(int(a.integer("threads", num_threads(), 1, 1024)));
  a.finish();
  const std::vector<std::string> args = a.positional();
  if (args.size() != 3) throw UsageError("give a run folder or checkpoint and two shapes A and B");
  if (out.empty()) throw UsageError("--out DIR is required");
  TrainedModel t = load_trained(args[0]);
  const int vertices = run_vertex_count(t.config.data, int(t.config.model.points));
  std::vector<Sample> ends;
  std::vector<Eigen::VectorXd> z;
  for (size_t i = 1; i < 3; ++i) {
    ends.push_back(load_query(args[i], vertices));
    check_vertices_for_k(args[i], ends.back().V.rows(), t.config.model.k);
    const std::vector<float> zi = encode_shape(*t.model, ends.back().V);
    z.push_back(Eigen::Map<const Eigen::VectorXf>(zi.data(), Eigen::Index(zi.size())).cast<double>());
    if (sphere && z.back().norm() == 0.0)
      throw Error(args[i] + ": its latent is all zeros, which has no direction for --sphere (use the straight line)");
  }
  std::error_code err;
  fs::create_directories(out, err);
  if (err) throw Error(out + ": cannot create the folder: " + err.message());
  const std::vector<View> front{standard_views().front()};
  std::vector<Image> tiles{render_grid({{"A " + ends[0].name, ends[0].V, ends[0].F, {230, 150, 90}, {}}}, front, "")};
  for (int64_t i = 0; i < steps; ++i) {
    const double s = double(i) / double(steps - 1);
    const std::vector<float> zi = latent_between(z[0], z[1], s, sphere);
    const Reconstruction r = decode_latent(*t.model, zi);
    MatrixX3u8 colour(r.points.rows(), 3);
    std::vector<Rgb> point_colour;
    for (Eigen::Index p = 0; p < r.points.rows(); ++p) {
      const Rgb c = patch_colour(r.patch(p));
      colour.row(p) << c.r, c.g, c.b;
      point_colour.push_back(c);
    }
    char base[32], label[32];
    std::snprintf(base, sizeof base, "step_%02lld", (long long)i);
    std::snprintf(label, sizeof label, "t = %.3f", s);
    const std::string stem = (fs::path(out) / base).string();
    write_whole(stem + "_points.ply", [&](const std::string& p) { write_point_cloud_ply(p, r.points, nullptr, &colour); });
    write_whole(stem + "_patches.obj", [&](const std::string& p) { write_obj(p, r.patch_V, r.patch_F); });
    std::printf("%s_points.ply\n%s_patches.obj\n", stem.c_str(), stem.c_str());
    tiles.push_back(render_grid({{label, r.points, {}, {}, point_colour}}, front, ""));
  }
  tiles.push_back(render_grid({{"B " + ends[1].name, ends[1].V, ends[1].F, {230, 150, 90}, {}}}, front, ""));
  Image strip(tiles[0].width * int(tiles.size()), tiles[0].height + 30);
  const std::string title = std::string(sphere ? "great circle" : "straight line") + " in latent space from " +
                            ends[0].name + " to " + ends[1].name;
  const std::string heading = elide(title, strip.width - 20, 2);
  draw_text(strip, (strip.width - text_width(heading, 2)) / 2, 8, heading, kBlack, 2);
  for (size_t i = 0; i < tiles.size(); ++i) blit(strip, tiles[i], tiles[i].width * int(i), 30);
  const std::string png = (fs::path(out) / "interpolation.png").string();
  write_png(png, strip);
  std::printf("%s\n", png.c_str());
  return 0;
}

const Command kInterpolateCommand{"interpolate", kInterpUsage, "decode latents on the line (or great circle) from A to B",
                                  interpolate_command};

}  // namespace qloss
