// bench.cpp: `qloss bench` — measured performance, never a timed unit test.
//
//   qloss bench --chamfer [--batch 16] [--points 2500] [--threads T] [--reps 5] [--json FILE]
// times the Chamfer distance forward + backward on random points in the unit cube (as
// ../shared/bench/bench_chamfer.py does for PyTorch's dense version) and reports the median over
// --reps runs after one warm-up, and the peak resident memory added by one run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "losses/chamfer.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/memory.h"

namespace qloss {

static const char* kBenchUsage =
    "usage: qloss bench --chamfer [--batch B] [--points N] [--threads T] [--reps R] [--json FILE]";

static const char* kBenchHelp =
    "Measure performance.\n\n%s\n\n"
    "  --chamfer       time the Chamfer distance, forward + backward (the only mode so far)\n"
    "  --batch B       batch size (default 16)\n"
    "  --points N      points per set, N = M (default 2500)\n"
    "  --threads T     OpenMP threads (default: all cores)\n"
    "  --reps R        timed runs after one warm-up; the median is reported (default 5)\n"
    "  --json FILE     also write the figures as JSON\n\n"
    "Compare with PyTorch on the same machine, same thread count, back to back:\n"
    "  ../shared/bench/run_baseline.sh T bench_chamfer.py --batch 16 --points 2500\n";

static double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

static int bench_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  if (args.help()) {
    std::printf(kBenchHelp, kBenchUsage);
    return 0;
  }
  const bool chamfer_mode = args.flag("chamfer");
  const int64_t B = args.integer("batch", 16, 1, 4096), N = args.integer("points", 2500, 1, 1 << 22);
  const int64_t threads = args.integer("threads", num_threads(), 1, 1024), reps = args.integer("reps", 5, 1, 1000);
  const std::string json = args.text("json", "");
  args.finish();
  if (!chamfer_mode) throw UsageError("choose what to measure: --chamfer");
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
    std::ofstream out(json);
    out << "{\"what\": \"chamfer\", \"batch\": " << B << ", \"points\": " << N << ", \"threads\": " << threads
        << ", \"forward_s\": " << median(fwd) << ", \"backward_s\": " << median(bwd) << ", \"total_s\": " << median(total)
        << ", \"peak_added_mb\": " << mb << "}\n";
    if (!out) throw Error("cannot write " + json);
  }
  return 0;
}

const Command kBenchCommand{"bench", kBenchUsage, "measure performance (Chamfer forward + backward)", bench_command};

}  // namespace qloss
