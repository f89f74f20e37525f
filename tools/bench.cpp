// bench.cpp: `qloss bench` — measured performance, never a timed unit test.
//
//   qloss bench [--preset paper] [--batch 4] [--points 2500] [--threads T] [--steps 5] [--warmup 2]
//               [--mesh FILE] [--json FILE] [--ops]
// times full training steps — tools/train/train_step.h's train_step(), exactly what `qloss train` runs —
// on the input tools/scripts/baseline/bench_step.py builds for PyTorch (tools/bench_step.h), and reports
// the median / min / max step time, the median step's stages (core/profile.h), GFLOP/s against the
// machine's sgemm speed, and the peak resident memory.
//
//   qloss bench --chamfer [--batch 16] [--points 2500] [--threads T] [--reps 5] [--json FILE]
// times the Chamfer distance forward + backward on random points in the unit cube (as
// tools/scripts/baseline/bench_chamfer.py does for PyTorch's dense version) and reports the median over
// --reps runs after one warm-up, and the peak resident memory added by one run.
//
//   mpirun -n R qloss-mpi bench [the same flags]
// the training step data-parallel (tools/mpi/): each rank steps on its B / R shapes of the batch, and
// the report adds, per step, the time rank 0 spent in communication and the bytes it sent.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <vector>

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "core/io/json.h"
#include "core/parallel.h"
#include "core/profile.h"
#include "core/rng.h"
#include "core/tree_sum.h"
#include "losses/chamfer.h"
#include "core/batch_comm.h"
#include "nn/layers.h"
#include "tools/bench_step.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/memory.h"
#include "tools/train/shard.h"
#include "tools/train/train_step.h"

namespace qloss {

static const char* kBenchUsage =
    "usage: qloss bench [--preset paper|lite] [--batch B] [--points N] [--encoder-points M] [--threads T]\n"
    "                   [--steps S] [--warmup W] [--mesh FILE] [--json FILE] [--ops] [--kernels plain|fast]\n"
    "       qloss bench --chamfer [--batch B] [--points N] [--threads T] [--reps R] [--json FILE]";

// The stages of a step, in order, as the StageTimer scopes name them, and what each one covers.
// Stages are flat (core/profile.h): an inner scope's time is taken out of the outer one.
struct StageInfo {
  const char* name;
  const char* covers;
};
static const StageInfo kStages[] = {
    {"knn", "k nearest neighbours of each EdgeConv layer in its input's feature space (forward only)"},
    {"edge features", "the EdgeConv layers: the edge features [f_i, f_j - f_i] of every point and neighbour\n"
                      "                  through the 1x1 conv, batch norm, LeakyReLU, max over the neighbours\n"
                      "                  (nn/edge_conv.h; in the fast tier one fused op per layer)"},
    {"encoder convs", "the rest of the encoder: conv5, batch norm, LeakyReLU, max over the points; Linear,\n"
                      "                  batch norm, ReLU"},
    {"decoder", "the AtlasNet forward: random uv, the patch MLPs, concatenation"},
    {"loss", "Chamfer (both nearest-neighbour searches) and quadric loss, forward"},
    {"backward", "zero_grad and the reverse sweep of the tape: every op's gradient"},
    {"optimiser", "the Adam step"},
    {"other", "the rest of the step, outside every stage timer (e.g. the finiteness checks)"},
};

static const char* kBenchHelp =
    "Measure performance.\n\n%s\n\n"
    "Training step (the default): the median time of a full training step as `qloss train` runs it\n"
    "(tools/train/train_step.cpp): forward (DGCNN encoder, AtlasNet decoder with random uv), Chamfer +\n"
    "quadric loss with weights 1 and 1 and the paper code's reduction (sum over points, mean over the\n"
    "batch: dg_atlasnet.py's chamfer_quadric), backward, Adam at lr 1e-4. The model starts from the\n"
    "paper's initialisation; W warm-up steps, then S timed steps, alternating two batches. Input as\n"
    "tools/scripts/baseline/bench_step.py's: the mesh of --mesh, by default the 2500-vertex ABC mesh\n"
    "$QLOSS_SHARED/data/abc/nitinagarwal__QuadricLoss/sample.obj (a generated part when\n"
    "$QLOSS_SHARED is unset or lacks it, and the output says so), as B copies randomly rotated,\n"
    "scaled by U(0.5, 1.5) along x and z and normalised to the unit sphere, with their vertex\n"
    "quadrics. N < 2500: a random vertex subset; N > 2500: the mesh refined to N vertices by\n"
    "longest-edge bisection. Output points: N rounded down to a multiple of the 25 patches.\n\n"
    "  --preset P      paper (default) or lite (see `qloss train --help`)\n"
    "  --batch B       shapes per step (default 4, at least 2 for batch norm; --chamfer: 16, at least 1)\n"
    "  --points N      input points per shape (default 2500; at least 25 and k)\n"
    "  --encoder-points M  the encoder sees M of the N points, as `qloss train --encoder-points` (default: all)\n"
    "  --threads T     OpenMP threads (default: all cores)\n"
    "  --kernels K     fast (default) or plain: the tier to time (core/kernels.h; qloss train --help)\n"
    "  --steps S       timed steps (default 5)\n"
    "  --warmup W      untimed steps first (default 2)\n"
    "  --mesh FILE     the mesh to copy instead of sample.obj ('part': the generated one)\n"
    "  --json FILE     also write the figures as JSON\n"
    "  --ops           split the backward by op: each op's gradient as a stage \"backward: OP\" (the op\n"
    "                  names of core/op_list.h), after the table's stages; \"backward\" keeps the rest.\n"
    "                  In the fast tier the decoder's patches, whose backwards run one per thread\n"
    "                  (core/fast/wave_sweep.h's NodeGroup), are one stage, \"backward: groups at once\"\n\n"
    "Reported: median / min / max step time; the stages of the median step (the lower middle one for\n"
    "even S), from core/profile.h's stage timers:\n"
    "%s\n"
    "Each stage has two more columns (with T > 1): serial, its seconds outside the multi-threaded\n"
    "parallel loops (core/parallel.h), where one thread works and the others wait; and waiting, the\n"
    "thread-seconds threads spent inside those loops waiting for the others' chunks. A step that kept\n"
    "every thread busy would take (T x step - (T - 1) x serial - waiting) / T. The products column:\n"
    "the seconds inside core/gemm.h's matrix products (thread-seconds / T: a product outside parallel\n"
    "loops holds all T threads, one inside a loop's chunk its own); the rest of a stage is its\n"
    "elementwise passes, selections and sums. The line \"products\" gives their total, the GFLOP/s\n"
    "inside them (the executed count below over their seconds) and the step they would allow at\n"
    "sgemm speed with the rest unchanged.\n\n"
    "FLOP per step: the naive count (the composed model's matrix products, 2 FLOP per multiply-add, x3\n"
    "for forward + backward, k-NN forward only; 172.3 GFLOP for the paper model at B = 4, N = 2500, as\n"
    "the baseline README) and the count qloss executes (formulas in tools/bench_step.h), as GFLOP/s,\n"
    "against the sgemm speed of a 2048^3 product through core's matmul at T threads (median of 3).\n"
    "Peak RSS: the process's high-water mark after the steps (bench_step.py reports ru_maxrss).\n"
    "Under mpirun (mpirun -n R qloss-mpi bench ...): each of the R ranks steps on its shard of the B\n"
    "shapes, as qloss-mpi train's (B / R each when R is a power of two dividing B; the shards' sizes\n"
    "are printed), and rank 0 reports also the seconds per step inside the deterministic sums\n"
    "(BatchNorm's statistics, the loss, the gradients: tools/mpi/mpi_comm.h), their count and the\n"
    "bytes it sent per step; the stage \"communication\" is the gradients' part.\n\n"
    "Compare with PyTorch on the same machine, nothing else running, back to back, same T:\n"
    "  qloss bench --preset paper --batch 4 --threads 1\n"
    "  (cd tools/scripts/baseline && ./run_baseline.sh 1 bench_step.py --batch 4 --json torch_1.json)\n"
    "  qloss bench --preset paper --batch 4 --threads 2\n"
    "  (cd tools/scripts/baseline && ./run_baseline.sh 2 bench_step.py --batch 4 --json torch_2.json)\n"
    "run_baseline.sh is PyTorch at its best (glibc keeps freed memory: faster, more RSS); its default\n"
    "memory mode, the fair reference for peak RSS:\n"
    "  (cd tools/scripts/baseline && OMP_NUM_THREADS=T /usr/bin/python3 bench_step.py --batch 4 --threads T)\n"
    "bench_step.py has no lite model (its encoder widths are fixed). tools/scripts/bench_compare.sh\n"
    "runs the whole comparison and writes a Markdown table.\n\n"
    "Chamfer (--chamfer): the Chamfer distance forward + backward on random points in the unit cube,\n"
    "N = M; the median of R timed runs (default 5) after one warm-up, and the peak memory added by one\n"
    "run. Compare with:\n"
    "  tools/scripts/baseline/run_baseline.sh T bench_chamfer.py --batch 16 --points 2500\n";

static std::string stage_help() {
  std::string s;
  for (const StageInfo& st : kStages)
    s += "  " + std::string(st.name) + std::string(16 - std::strlen(st.name), ' ') + st.covers + "\n";
  return s;
}

static int chamfer_mode(int64_t B, int64_t N, int64_t threads, int64_t reps, const std::string& json) {
  set_num_threads(int(threads));
  Rng rng(0, 0);
  std::vector<double> fwd, bwd, total;
  int64_t added = 0;
  for (int64_t rep = 0; rep <= reps; ++rep) {
    std::vector<float> x(size_t(B * N * 3)), y(size_t(B * N * 3));
    for (float& v : x) v = rng.uniform();
    for (float& v : y) v = rng.uniform();
    Tensor X = Tensor::from({B, N, 3}, std::move(x)), Y = Tensor::from({B, N, 3}, std::move(y), true);
    const int64_t before = resident_bytes();
    reset_peak_resident();
    const auto t0 = std::chrono::steady_clock::now();
    ChamferResult c = chamfer(X, Y, Reduction::PaperSum);
    const double t1 = seconds_since(t0);
    c.loss.backward();
    const double t2 = seconds_since(t0);
    if (rep == 0) continue;  // warm-up
    fwd.push_back(t1);
    bwd.push_back(t2 - t1);
    total.push_back(t2);
    added = std::max(added, peak_resident_bytes() - before);
  }
  const double mb = double(added) / (1024.0 * 1024.0);
  std::printf("chamfer B=%lld N=M=%lld threads=%lld: forward %.4f s, backward %.4f s, total %.4f s (median of %lld); "
              "peak memory added %.1f MB\n",
              (long long)B, (long long)N, (long long)threads, median(fwd), median(bwd), median(total), (long long)reps, mb);
  if (!json.empty()) {
    std::ostringstream out;
    out << "{\"what\": \"chamfer\", \"batch\": " << B << ", \"points\": " << N << ", \"threads\": " << threads
        << ", \"forward_s\": " << median(fwd) << ", \"backward_s\": " << median(bwd) << ", \"total_s\": " << median(total)
        << ", \"peak_added_mb\": " << mb << "}\n";
    write_file_atomically(json, out.str());
  }
  return 0;
}

struct StepOptions {
  ModelConfig model;
  int64_t B = 4, N = 2500, threads = 1, steps = 5, warmup = 2;
  std::string mesh, json;
  bool ops = false;  // --ops: the backward per op
};

struct StepTiming {
  double seconds = 0.0;
  std::vector<StageTime> stages;  // as profile_read() gives them
  BatchTraffic traffic;           // this step's sums across ranks (mpirun)
};

// Shapes [lo, hi) of a batch: this rank's shard under mpirun.
static LossTargets shard_targets(const LossTargets& t, int64_t lo, int64_t hi) {
  auto rows = [&](const Tensor& x) {  // an input no loss here uses may be left undefined
    if (!x.defined()) return Tensor();
    const int64_t per = x.numel() / x.size(0);
    std::vector<float> v(x.data() + lo * per, x.data() + hi * per);
    return Tensor::from({hi - lo, x.size(1), x.size(2)}, std::move(v));
  };
  LossTargets s{rows(t.points), rows(t.quadrics), rows(t.normals), {}};
  if (!t.meshes.empty()) s.meshes.assign(t.meshes.begin() + lo, t.meshes.begin() + hi);
  return s;
}

static BatchTraffic traffic_since(const BatchTraffic& before) {
  const BatchTraffic now = batch_comm().traffic();
  return {now.calls - before.calls, now.values - before.values, now.bytes_sent - before.bytes_sent,
          now.seconds - before.seconds};
}

// The stages of one step in kStages order, stages the table does not know before "other". "other"
// also takes the microseconds of the step outside its timer (serial), so the stages add up to the step.
static std::vector<StageTime> ordered_stages(const StepTiming& step) {
  std::vector<StageTime> out, rest = step.stages;
  double covered = 0.0;
  for (const StageTime& s : rest) covered += s.seconds;
  auto take = [&](const std::string& name) {
    auto it = std::find_if(rest.begin(), rest.end(), [&](const StageTime& s) { return s.name == name; });
    if (it == rest.end()) return StageTime{name, 0.0, 0.0, 0.0, 0.0};
    StageTime found = *it;
    rest.erase(it);
    return found;
  };
  for (const StageInfo& st : kStages) {
    if (std::string(st.name) == "other") {
      StageTime other = take("other");
      other.seconds += step.seconds - covered;
      other.serial += step.seconds - covered;
      out.insert(out.end(), rest.begin(), rest.end());
      out.push_back(other);
    } else {
      out.push_back(take(st.name));
    }
  }
  return out;
}

// ordered_stages with the products in seconds (thread-seconds / T), and the column sums: the
// table `qloss bench` prints and writes.
struct StageTable {
  std::vector<StageTime> rows;
  StageTime total;
};
static StageTable stage_table(const StepTiming& step, int64_t threads) {
  StageTable t{ordered_stages(step), StageTime{"total", step.seconds}};
  for (StageTime& s : t.rows) {
    s.products /= double(threads);
    t.total.serial += s.serial;
    t.total.waiting += s.waiting;
    t.total.products += s.products;
  }
  return t;
}

static void write_step_json(const StepOptions& o, const BenchInput& in, const std::vector<StepTiming>& steps,
                            const StepTiming& mid, double med, const StepFlops& flops, double sgemm, double rss_mb,
                            int64_t params) {
  Json j = Json::object();
  j.set("what", Json::string("train_step"));
  j.set("preset", Json::string(o.model.preset));
  j.set("params", Json::integer(params));
  j.set("batch", Json::integer(o.B));
  j.set("points", Json::integer(o.N));
  j.set("encoder_points", Json::integer(o.model.encoder_points > 0 ? std::min(o.N, o.model.encoder_points) : o.N));
  j.set("output_points", Json::integer(o.model.points));
  j.set("patches", Json::integer(o.model.patches));
  j.set("k", Json::integer(o.model.k));
  j.set("threads", Json::integer(o.threads));
  j.set("kernels", Json::string(kernels_name(kernels())));
  j.set("warmup", Json::integer(o.warmup));
  j.set("steps", Json::integer(o.steps));
  j.set("input", Json::string(in.source));
  j.set("input_points", Json::string(in.points));
  j.set("loss", Json::string("chamfer=1,quadric=1"));
  j.set("reduction", Json::string("paper"));
  j.set("lr", Json::number(1e-4));
  Json times = Json::array();
  for (const StepTiming& s : steps) times.push_back(Json::number(s.seconds));
  j.set("step_s", times);
  j.set("median_s", Json::number(med));
  const auto [fastest, slowest] =
      std::minmax_element(steps.begin(), steps.end(), [](auto& a, auto& b) { return a.seconds < b.seconds; });
  j.set("min_s", Json::number(fastest->seconds));
  j.set("max_s", Json::number(slowest->seconds));
  Json stages = Json::object(), serial = Json::object(), waiting = Json::object(), products = Json::object();
  const StageTable table = stage_table(mid, o.threads);
  for (const StageTime& s : table.rows) {
    stages.set(s.name, Json::number(s.seconds));
    serial.set(s.name, Json::number(s.serial));
    waiting.set(s.name, Json::number(s.waiting));
    products.set(s.name, Json::number(s.products));
  }
  j.set("median_step_s", Json::number(mid.seconds));
  j.set("stages_s", stages);
  j.set("stages_serial_s", serial);
  j.set("stages_waiting_s", waiting);
  j.set("stages_products_s", products);
  j.set("median_step_serial_s", Json::number(table.total.serial));
  j.set("median_step_waiting_s", Json::number(table.total.waiting));
  j.set("median_step_products_s", Json::number(table.total.products));
  j.set("gflops_in_products", Json::number(flops.executed / table.total.products * 1e-9));
  j.set("flop_naive", Json::number(flops.naive));
  j.set("flop_executed", Json::number(flops.executed));
  j.set("gflops_naive", Json::number(flops.naive / med * 1e-9));
  j.set("gflops_executed", Json::number(flops.executed / med * 1e-9));
  j.set("sgemm_gflops", Json::number(sgemm));
  j.set("peak_rss_mb", Json::number(rss_mb));
  if (batch_comm().size() > 1) {
    j.set("ranks", Json::integer(batch_comm().size()));
    j.set("median_step_comm_s", Json::number(mid.traffic.seconds));
    j.set("median_step_comm_sums", Json::integer(mid.traffic.calls));
    j.set("median_step_bytes_sent", Json::integer(mid.traffic.bytes_sent));
  }
  write_file_atomically(o.json, to_json(j, 1) + "\n");
}

static int step_mode(const StepOptions& o) {
  set_num_threads(int(o.threads));
  const BenchInput in = bench_input(o.mesh, o.B, o.N, 0);
  const int rank = batch_comm().rank(), ranks = batch_comm().size();
  const Shard part = shard_of(o.B, rank, ranks);  // as qloss-mpi train's (tools/train/shard.h)
  const int64_t lo = part.lo, hi = part.hi;
  const BatchShard shard{lo, ranks > 1 ? o.B : 0};
  const std::array<LossTargets, 2> mine =
      ranks > 1 ? std::array<LossTargets, 2>{shard_targets(in.batches[0], lo, hi), shard_targets(in.batches[1], lo, hi)}
                : in.batches;
  AutoEncoder model(o.model);
  Rng init_rng(0, 1);
  init_parameters(model, InitScheme::Paper, init_rng);
  model.train();
  Adam opt(model.named_parameters(), AdamOptions{1e-4, 0.9, 0.999, 1e-8, 0.0});
  const LossWeights weights{1.0, 1.0};
  std::printf("qloss bench: training step, %s model (%lld parameters), batch %lld, threads %lld, %s kernels\n",
              o.model.preset.c_str(), (long long)model.parameter_count(), (long long)o.B, (long long)o.threads,
              kernels_name(kernels()));
  if (ranks > 1) {
    std::string sizes;  // the tree's shards (shard.h): e.g. 4, 4, 8 shapes over 3 ranks at B = 16
    const std::vector<int64_t> bounds = tree_shards(o.B, ranks);
    for (int r = 0; r < ranks; ++r) sizes += (r ? ", " : "") + std::to_string(bounds[size_t(r) + 1] - bounds[size_t(r)]);
    std::printf("ranks:  %d under MPI, shards of %s shapes\n", ranks, sizes.c_str());
  }
  std::printf("input:  %s\n        %lld copies, %s; %lld output points (%lld patches x %lld)\n", in.source.c_str(),
              (long long)o.B, in.points.c_str(), (long long)o.model.points, (long long)o.model.patches,
              (long long)(o.model.points / o.model.patches));
  std::printf("steps:  %lld warm-up, %lld timed, two batches alternating; loss chamfer=1, quadric=1 (paper "
              "reduction); Adam lr 1e-4\n\n",
              (long long)o.warmup, (long long)o.steps);

  profile_enable(true);
  profile_ops(o.ops);
  std::vector<StepTiming> steps;
  for (int64_t i = 0; i < o.warmup + o.steps; ++i) {
    Rng uv = Rng(0, 4).split(uint64_t(i));
    const std::string where = "bench step " + std::to_string(i + 1);
    profile_reset();
    const BatchTraffic before = batch_comm().traffic();
    const auto t0 = std::chrono::steady_clock::now();
    LossValues v;
    {
      StageTimer other("other");  // every stage is nested in it: "other" keeps what none of them covers
      v = train_step(model, opt, mine[size_t(i % 2)], uv, StepLoss{weights, Reduction::PaperSum, std::nullopt, where, shard});
    }
    StepTiming s{seconds_since(t0), profile_read(), traffic_since(before)};  // v: the whole batch's loss
    std::printf("%-7s %3lld  %8.3f s  ", i < o.warmup ? "warm-up" : "step", (long long)(i + 1), s.seconds);
    for (const auto& [name, value] : v.terms) std::printf(" %s %.5g", name.c_str(), value);
    std::printf("\n");
    std::fflush(stdout);
    if (i >= o.warmup) steps.push_back(std::move(s));
  }
  profile_enable(false);
  const double rss_mb = double(peak_resident_bytes()) / (1024.0 * 1024.0);

  std::vector<double> seconds;
  for (const StepTiming& s : steps) seconds.push_back(s.seconds);
  const double med = median(seconds);
  std::vector<StepTiming> sorted = steps;
  std::sort(sorted.begin(), sorted.end(), [](auto& a, auto& b) { return a.seconds < b.seconds; });
  const StepTiming& mid = sorted[(sorted.size() - 1) / 2];
  StepFlops flops = step_flops(o.model, o.B, o.N);
  if (plain_kernels()) flops.executed = flops.naive;  // the plain tier runs the composed model
  const double sgemm = sgemm_gflops(2048, 3);

  std::printf("\nstep time   median %.3f s   min %.3f s   max %.3f s   (%lld steps)\n\n", med, sorted.front().seconds,
              sorted.back().seconds, (long long)o.steps);
  std::printf("stage of the median step   seconds    share    serial   waiting  products\n");
  const StageTable table = stage_table(mid, o.threads);
  for (const StageTime& s : table.rows)
    std::printf("  %-24s %8.3f  %6.1f %%  %8.3f  %8.3f  %8.3f\n", s.name.c_str(), s.seconds,
                100.0 * s.seconds / mid.seconds, s.serial, s.waiting, s.products);
  const StageTime& all = table.total;
  std::printf("  %-24s %8.3f  %6.1f %%  %8.3f  %8.3f  %8.3f\n\n", "total", all.seconds, 100.0, all.serial,
              all.waiting, all.products);
  std::printf("work     %.1f GFLOP per step naive (the composed model), %.1f GFLOP executed\n", flops.naive * 1e-9,
              flops.executed * 1e-9);
  std::printf("speed    %.1f GFLOP/s executed (%.1f naive) = %.1f %% of sgemm, %.1f GFLOP/s (2048^3 through core "
              "matmul, threads %lld)\n",
              flops.executed / med * 1e-9, flops.naive / med * 1e-9, 100.0 * flops.executed / med * 1e-9 / sgemm, sgemm,
              (long long)o.threads);
  const double at_sgemm = flops.executed * 1e-9 / sgemm + (mid.seconds - all.products);
  std::printf("products %.3f s of the median step in core/gemm.h's products (thread-seconds / %lld), %.1f GFLOP/s\n"
              "         executed inside them; the rest %.3f s. At sgemm speed the products would take %.3f s:\n"
              "         a %.3f s step, %.1f %% of sgemm.\n",
              all.products, (long long)o.threads, flops.executed / all.products * 1e-9, mid.seconds - all.products,
              flops.executed * 1e-9 / sgemm, at_sgemm, 100.0 * flops.executed * 1e-9 / at_sgemm / sgemm);
  std::printf("memory   peak RSS %.0f MB (the process's high-water mark over the steps)\n", rss_mb);
  if (ranks > 1)
    std::printf("comm     %.3f s of the median step in %lld deterministic sums (%.1f %%), %.2f MB sent by rank 0 "
                "(%lld values summed)\n",
                mid.traffic.seconds, (long long)mid.traffic.calls, 100.0 * mid.traffic.seconds / mid.seconds,
                double(mid.traffic.bytes_sent) / 1e6, (long long)mid.traffic.values);
  if (!o.json.empty() && rank == 0) write_step_json(o, in, steps, mid, med, flops, sgemm, rss_mb, model.parameter_count());
  return 0;
}

static int bench_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  if (args.help()) {
    std::printf(kBenchHelp, kBenchUsage, stage_help().c_str());
    return 0;
  }
  const bool chamfer = args.flag("chamfer");
  // A training step needs B >= 2: batch norm over the latent (B, L) has one value per channel otherwise.
  const int64_t B = args.integer("batch", chamfer ? 16 : 4, chamfer ? 1 : 2, 4096);
  const int64_t N = args.integer("points", 2500, 1, 1 << 22);
  const int64_t threads = args.integer("threads", num_threads(), 1, 1024);
  const std::string json = args.text("json", "");
  if (chamfer) {
    const int64_t reps = args.integer("reps", 5, 1, 1000);
    args.finish();
    return chamfer_mode(B, N, threads, reps, json);
  }
  StepOptions o;
  const std::string preset = args.text("preset", "paper");
  if (preset != "paper" && preset != "lite") throw UsageError("--preset must be lite or paper, got '" + preset + "'");
  o.model = model_preset(preset);
  o.B = B;
  o.N = N;
  o.threads = threads;
  o.steps = args.integer("steps", 5, 1, 10000);
  o.warmup = args.integer("warmup", 2, 0, 10000);
  o.model.encoder_points = args.integer("encoder-points", 0, 1, 1 << 22);
  o.mesh = args.text("mesh", default_bench_mesh());
  if (o.mesh == "part") o.mesh.clear();  // the generated stand-in, as without $QLOSS_SHARED
  o.json = json;
  o.ops = args.flag("ops");
  set_kernels(kernels_flag(args));
  if (plain_kernels() && batch_comm().size() > 1) throw UsageError("--kernels plain runs in one process (qloss-mpi: fast)");
  args.finish();
  if (N < o.model.patches || N < o.model.k)
    throw UsageError("--points must be at least " + std::to_string(std::max(o.model.patches, o.model.k)) +
                     " (one point per patch, and k neighbours), got " + std::to_string(N));
  o.model.points = N / o.model.patches * o.model.patches;
  return step_mode(o);
}

const Command kBenchCommand{"bench", kBenchUsage, "measure performance (a training step; --chamfer: the Chamfer loss)",
                            bench_command};

}  // namespace qloss
