// bench_step.cpp: the benchmark's input batches, FLOP count and GEMM peak.
#include "tools/bench_step.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <numeric>

#include "core/error.h"
#include "core/ops.h"
#include "core/rng.h"
#include "geometry/normalize_unit_sphere.h"
#include "geometry/parts/parts.h"
#include "geometry/read_mesh.h"
#include "geometry/refine.h"
#include "geometry/resample_to_count.h"
#include "tools/train/batch.h"

namespace qloss {

namespace fs = std::filesystem;

static const char* kSharedMesh = "data/abc/nitinagarwal__QuadricLoss/sample.obj";

std::string default_bench_mesh() {
  const char* env = std::getenv("QLOSS_SHARED");
  if (!env || !*env) return "";
  const fs::path mesh = fs::path(env) / kSharedMesh;
  return fs::exists(mesh) ? mesh.lexically_normal().string() : "";
}

// A uniformly random rotation (as bench_step.py): the unit quaternion of four normal draws.
static Eigen::Matrix3d random_rotation(Rng& rng) {
  Eigen::Vector4d q;
  for (int i = 0; i < 4; ++i) q[i] = rng.normal();
  q.normalize();
  const double a = q[0], b = q[1], c = q[2], d = q[3];
  Eigen::Matrix3d R;
  R << a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c),
      2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b),
      2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d;
  return R;
}

// The first N of a random permutation of 0 .. n − 1 (partial Fisher-Yates).
static std::vector<int64_t> random_subset(int64_t n, int64_t N, Rng& rng) {
  std::vector<int64_t> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), int64_t(0));
  for (int64_t i = 0; i < N; ++i) std::swap(order[size_t(i)], order[size_t(i + rng.below(uint32_t(n - i)))]);
  order.resize(size_t(N));
  return order;
}

// Rows keep[b] of sample b of every per-vertex tensor (C channels per row). The topologies do not
// survive a vertex subset: they are dropped (only the surface and normal losses read them).
static LossTargets vertex_subset(const LossTargets& t, const std::vector<std::vector<int64_t>>& keep) {
  const int64_t B = t.points.size(0), n = t.points.size(1), N = int64_t(keep[0].size());
  auto rows = [&](const Tensor& x) {
    const int64_t C = x.size(2);
    std::vector<float> out(size_t(B * N * C));
    for (int64_t b = 0; b < B; ++b)
      for (int64_t i = 0; i < N; ++i)
        std::copy_n(x.data() + (b * n + keep[size_t(b)][size_t(i)]) * C, C, out.data() + (b * N + i) * C);
    return Tensor::from({B, N, C}, std::move(out));
  };
  return LossTargets{rows(t.points), rows(t.quadrics), rows(t.normals), {}};
}

BenchInput bench_input(const std::string& mesh_path, int64_t B, int64_t N, uint64_t seed) {
  BenchInput in;
  MatrixX3d V;
  MatrixX3i F;
  if (!mesh_path.empty()) {
    read_mesh(mesh_path, V, F);
    in.source = mesh_path;
  } else {
    const PartRecipe recipe{"flange", 1, 3000};
    MatrixX3d V0;
    MatrixX3i F0;
    make_part(recipe, V0, F0);
    resample_to_count(V0, F0, 2500, V, F);
    in.source = "no mesh (--mesh, $QLOSS_SHARED): the generated part '" + part_recipe_line(recipe) +
                "' resampled to 2500 vertices";
  }
  const int64_t n = V.rows();
  if (N > n) {
    MatrixX3d Vr;
    MatrixX3i Fr;
    refine(V, F, int(N), Vr, Fr);
    in.points = "the " + std::to_string(n) + " vertices refined to " + std::to_string(N) + " by longest-edge bisection";
    V = std::move(Vr);
    F = std::move(Fr);
  } else {
    in.points = N == n ? "all " + std::to_string(n) + " vertices"
                       : "a random subset of " + std::to_string(N) + " of the " + std::to_string(n) + " vertices";
  }
  QLOSS_CHECK(V.rows() >= N, "bench: the mesh has ", V.rows(), " vertices after refinement, fewer than ", N);
  const MeshTopology topology = mesh_topology(F, V.rows());
  Rng rng(seed, 5);
  for (LossTargets& batch : in.batches) {
    std::vector<MatrixX3d> copies;
    std::vector<std::vector<int64_t>> keep;
    for (int64_t b = 0; b < B; ++b) {
      const Eigen::Vector3d scale(rng.uniform(0.5f, 1.5f), 1.0, rng.uniform(0.5f, 1.5f));
      MatrixX3d U = (V * scale.asDiagonal()) * random_rotation(rng);
      normalize_unit_sphere(U, U);
      copies.push_back(std::move(U));
      keep.push_back(random_subset(V.rows(), N, rng));
    }
    std::vector<MeshBatchItem> items;
    for (const MatrixX3d& U : copies) items.push_back({&U, &F, &topology});
    batch = make_targets(items);
    if (V.rows() > N) batch = vertex_subset(batch, keep);
  }
  return in;
}

StepFlops step_flops(const ModelConfig& c, int64_t B, int64_t N) {
  // n: the points the encoder sees (ModelConfig::encoder_points of the N); the losses see all N.
  const double b = double(B), k = double(c.k), P = double(c.points),
               n = double(c.encoder_points > 0 ? std::min(N, c.encoder_points) : N);
  double edge = 0.0, fused_edge = 0.0, knn = 0.0, widths = 0.0, D = 3.0;
  for (int64_t C : c.edge_widths) {
    edge += b * n * k * 2.0 * D * double(C);
    fused_edge += (widths == 0.0 ? 8.0 : 12.0) * b * n * D * double(C);
    knn += b * n * n * D;
    widths += double(C);
    D = double(C);
  }
  const double head = b * n * widths * double(c.embedding) + b * double(c.embedding) * double(c.latent);
  const int64_t c1 = c.latent + 2, c2 = c1 / 2, c3 = c1 / 4;
  const double decoder = b * P * double(c1 * c1 + c1 * c2 + c2 * c3 + 3 * c3);
  const double chamfer = 3.0 * b * double(N) * P;
  StepFlops f;
  f.naive = 6.0 * (edge + head + decoder + chamfer) + 2.0 * knn;
  // patch_input: forward and backward of the uv part (8 b P c1) and of W_z z once per shape (6 per
  // multiply-add); patch_front runs its forward once more in the backward, recomputing conv1's output.
  const double factored_patch_input = 8.0 * b * P * double(c1) + 6.0 * double(c.patches) * b * double(c1 * c.latent),
               recomputed_patch_input = 4.0 * b * P * double(c1) + 2.0 * double(c.patches) * b * double(c1 * c.latent);
  const double E = double(c.embedding), W = widths;
  const double factored_head = 2.0 * b * n * W * E + 4.0 * b * n * W * W + 4.0 * E * W * W + 4.0 * b * E * W;
  f.executed = f.naive - 6.0 * edge + fused_edge - 6.0 * b * P * double(c1 * c1) + factored_patch_input +
               recomputed_patch_input - 6.0 * b * n * W * E + factored_head;
  return f;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  QLOSS_CHECK(!v.empty(), "median of no values");
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double sgemm_gflops(int64_t n, int runs) {
  Rng rng(0, 6);
  std::vector<float> a(size_t(n * n)), b(size_t(n * n));
  for (float& v : a) v = rng.uniform(-1.0f, 1.0f);
  for (float& v : b) v = rng.uniform(-1.0f, 1.0f);
  const Tensor A = Tensor::from({n, n}, std::move(a)), Bm = Tensor::from({n, n}, std::move(b));
  std::vector<double> rates;
  for (int r = 0; r <= runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const Tensor C = matmul(A, Bm);
    const double t = seconds_since(t0);
    if (r > 0) rates.push_back(2.0 * double(n) * double(n) * double(n) / t * 1e-9);  // r = 0: warm-up
  }
  return median(rates);
}

}  // namespace qloss
