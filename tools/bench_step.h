// bench_step.h: what `qloss bench` feeds a timed training step and how it counts the work, as
// tools/scripts/baseline/bench_step.py does for the PyTorch baseline.
//
// Input: one mesh (by default the 2500-vertex ABC part nitinagarwal__QuadricLoss/sample.obj)
// as B copies, each scaled by diag(s_x, 1, s_z) with s ~ U(0.5, 1.5), rotated by a uniformly
// random rotation (a normalised 4-vector of normals as a quaternion) and normalised into the unit
// sphere, with its vertex quadrics. N input points per copy: all vertices when the mesh has N; a
// random subset of N vertices when it has more (quadrics of the whole mesh, as the baseline); the
// mesh refined to N vertices by longest-edge bisection (geometry/refine.h) when it has fewer.
#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "losses/targets.h"
#include "nn/autoencoder.h"

namespace qloss {

struct BenchInput {
  std::array<LossTargets, 2> batches;  // alternated by the timed steps, as the baseline
  std::string source;                  // the mesh file, or which generated part stood in for it
  std::string points;                  // how the N points were made from its vertices
};

// The optional ABC mesh $QLOSS_SHARED/data/abc/nitinagarwal__QuadricLoss/sample.obj, or "" when
// $QLOSS_SHARED is unset or has no such file (the bench then uses a generated part).
std::string default_bench_mesh();

// Two batches of B copies with N points each, drawn from Rng(seed, ...). An empty mesh_path
// stands in a generated part (geometry/parts/parts.h) resampled to 2500 vertices.
BenchInput bench_input(const std::string& mesh_path, int64_t B, int64_t N, uint64_t seed);

// Floating-point operations of one training step of model c on B shapes of N input points, for a
// GFLOP/s figure. Only the matrix products count (1 multiply-add = 2 FLOP); batch norm,
// activations, max, the losses' elementwise passes and Adam are left out. Per step, with P = c.points
// output points, EdgeConv input widths D_l (3, then C_1 .. C_3), widths C_l, embedding E, latent L,
// patch widths c1 = L + 2, c2 = c1 / 2, c3 = c1 / 4:
//   naive = 6 (B N k Σ_l 2 D_l C_l + B N E Σ_l C_l + B E L + B P (c1² + c1 c2 + c2 c3 + 3 c3) + 3 B N P)
//         + 2 B N² Σ_l D_l
// (the products of the composed model, x3 for forward + backward; the k-NN distance GEMMs run
// without gradient; the dense Chamfer's GEMM is 3 B N P). For the paper model at B = 4, N = 2500
// this is 172.3 GFLOP, the baseline README's figure.
//   executed = naive − 6 B N k Σ_l 2 D_l C_l + Σ_l (l = 1 ? 8 : 12) B N D_l C_l
//              − 6 B P c1² + 8 B P c1 + 6 patches B c1 L + (4 B P c1 + 2 patches B c1 L)
//              − 4 B N E W + 4 B N W² + 4 E W² + 4 B E W,   W = Σ_l C_l
// as qloss runs it. Each fused EdgeConv (nn/edge_conv.h) multiplies per point, not per edge:
// forward f [W1 − W2 | W2]ᵀ (B N D_l · 2 C_l multiply-adds), backward its weight gradient and,
// except for the first layer (whose input is data), its input gradient. Each patch's first layer
// (nn/atlasnet.cpp) is W_uv uv per point (forward and weight gradient, 2 c1 each) plus W_z z once
// per shape (forward, weight and input gradients, c1 L each); its forward runs once more in the
// backward, where patch_front recomputes conv1's output (the bracket). The head's backward (edge_conv.h)
// runs through the W x W scatter matrix of its centred input instead of two B N x E x W products:
// Xcᵀ Xc and Xc M over the points, W S and Wᵀ diag(β) W over the weights, and the argmax rows
// (B E W, twice). The fused Chamfer search costs 9 FLOP
// per pair in each direction, the same 18 B N P as the dense count. Update this with the kernels.
struct StepFlops {
  double naive = 0.0, executed = 0.0;
};
StepFlops step_flops(const ModelConfig& c, int64_t B, int64_t N);

// Timing: seconds since t0, and the median of a list (the mean of the middle two for an even count).
double seconds_since(std::chrono::steady_clock::time_point t0);
double median(std::vector<double> v);

// Single-precision GEMM speed through core's matmul: the median GFLOP/s (2 n³ FLOP each) of
// `runs` n x n x n products after one warm-up, at the current thread count.
double sgemm_gflops(int64_t n, int runs);

}  // namespace qloss
