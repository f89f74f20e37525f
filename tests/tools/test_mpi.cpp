// test_mpi.cpp: qloss-mpi under mpirun (issue #17, loopback, --oversubscribe) on the tiny setup of
// tiny_dataset.h: R = 2 and 4 ranks bit-identical to themselves; against one process at the same
// global batch, differences at rounding level only (what a missing BatchNorm sync, a wrong loss
// scale or a wrong shard draw would not give); --resume across rank counts; a killed rank.
// Registered only when qloss-mpi is built (tests/tools/CMakeLists.txt).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <tuple>
#include <vector>

#include "core/io/safetensors.h"
#include "core/rng.h"
#include "tests/tools/run_qloss.h"
#include "tests/tools/tiny_dataset.h"
#include "tools/render/metrics_csv.h"

namespace qloss::test {

namespace fs = std::filesystem;

// Open MPI refuses root unless told (CI runs as root); one thread per rank.
const char* const kMpiEnv = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1";

// tiny_dataset.h's six spheres with every vertex moved by up to 0.03 along each axis (core/rng.h):
// the spheres are symmetric, and exact ties between neighbour distances would make the kNN graphs
// of the deeper layers, whose features differ by rounding between rank counts, pick different
// neighbours — a discrete jump, not the rounding these tests measure.
std::string jittered_dataset(const std::string& tag) {
  const std::string dir = tiny_dataset(tag);
  Rng rng(11, 0);
  for (int i = 0; i < 6; ++i) {
    const std::string path = sample_path(dir, "shape" + std::to_string(i));
    Sample s = load_sample(path);
    for (Eigen::Index v = 0; v < s.V.rows(); ++v)
      for (int d = 0; d < 3; ++d) s.V(v, d) += 0.03 * (2.0 * rng.uniform_double() - 1.0);
    save_sample(path, s);
  }
  return dir;
}

// The tiny training of run_qloss.h's train_flags with a batch that 2 and 4 ranks divide (the 16
// shapes of an epoch, 4 x 4 augmented variants, in 4 batches of 4), the encoder on a random 12 of
// the 18 points (its per-shape draws) and a larger lr (the parameters move visibly).
std::string mpi_flags(const std::string& data, const std::string& out, int epochs) {
  return "train --data " + data + " --out " + out + " --epochs " + std::to_string(epochs) +
         " --preset lite --k 4 --latent 16 --patches 4 --points 24 --loss chamfer=1,quadric=1,l1=0.1"
         " --batch 4 --encoder-points 12 --lr 1e-3 --lr-step 2 --augment --seed 7 --threads 1";
}

// `mpirun -n ranks [wrapper] qloss-mpi ARGS`; env: further assignments, exported to every rank.
Ran run_mpi(int ranks, const std::string& args, const std::string& env = "", const std::string& wrapper = "") {
  std::string exports;
  std::istringstream words(env);
  for (std::string w; words >> w;) exports += " -x " + w.substr(0, w.find('='));
  return run_shell(std::string(kMpiEnv) + " " + env + " exec " + QLOSS_MPIRUN + " --oversubscribe -n " +
                   std::to_string(ranks) + exports + " " + wrapper + " " + QLOSS_MPI_BINARY + " " + args);
}

// `qloss ARGS` (ranks = 1) or `qloss-mpi ARGS` on that many ranks, which must exit with `code`.
void train_mpi(int ranks, const std::string& args, int code = 0) {
  const Ran r = ranks == 1 ? run_qloss(args) : run_mpi(ranks, args);
  INFO(r.output);
  REQUIRE(r.code == code);
}

// Parameters whose gradient is zero in exact arithmetic, since a BatchNorm follows them and removes
// any shift (the conv and Linear biases before one; the head's BN bias, followed by the max over
// points, a Linear and the latent's BN): their gradients are rounding noise, which Adam, dividing
// by its root mean square, turns into steps of ±lr. They differ between any two summation orders.
bool zero_gradient(const std::string& name) {
  const bool decoder_hidden_bias = name.rfind("decoder.", 0) == 0 &&
                                   (name.find(".conv1.bias") != std::string::npos ||
                                    name.find(".conv2.bias") != std::string::npos ||
                                    name.find(".conv3.bias") != std::string::npos);
  return decoder_hidden_bias || name == "encoder.1.bias" || name == "encoder.0.bn5.bias";
}

// ‖b − a‖ / ‖a − base‖ (without base: ‖a‖) over the F32 arrays named prefix + a parameter's name,
// but the zero-gradient parameters above; `worst` gets the parameter with the largest per-tensor
// ratio and that ratio.
double relative_difference(const SafetensorsFile& a, const SafetensorsFile& b, const SafetensorsFile* base,
                           const std::string& prefix, std::string& worst) {
  REQUIRE(a.arrays.size() == b.arrays.size());
  double apart = 0.0, size = 0.0, most = 0.0;
  for (const auto& [name, x] : a.arrays) {
    if (x.dtype != "F32" || name.rfind(prefix, 0) != 0) continue;
    const std::string param = name.substr(prefix.size());
    if (param.rfind("optimizer.", 0) == 0 || param.find("running_") != std::string::npos || zero_gradient(param))
      continue;
    const Array& y = b.arrays.at(name);
    const Array* x0 = base ? &base->arrays.at(name) : nullptr;
    REQUIRE(x.f32.size() == y.f32.size());
    double d = 0.0, m = 0.0;
    for (size_t i = 0; i < x.f32.size(); ++i) {
      d += std::pow(double(x.f32[i]) - double(y.f32[i]), 2);
      m += std::pow(double(x.f32[i]) - (x0 ? double(x0->f32[i]) : 0.0), 2);
    }
    apart += d, size += m;
    if (m > 0.0 && std::sqrt(d / m) > most) most = std::sqrt(d / m), worst = param;
  }
  REQUIRE(size > 0.0);
  worst.append(" ").append(std::to_string(most));
  return std::sqrt(apart / size);
}

// How far run b's parameters are from run a's, relative to how far training moved a's from `base`
// (the checkpoint both started from): ‖θ_b − θ_a‖ / ‖θ_a − θ_base‖ (BatchNorm buffers and Adam's
// moments follow from the parameters). With Adam, whose steps are about lr whatever the gradient's
// size, this is the share of the update that differs.
double update_difference(const std::string& base_path, const std::string& a_path, const std::string& b_path,
                         std::string& worst) {
  const SafetensorsFile base = load_safetensors(base_path);
  return relative_difference(load_safetensors(a_path), load_safetensors(b_path), &base, "", worst);
}

// How far run b's first Adam moment is from run a's, relative to a's: ‖m_b − m_a‖ / ‖m_a‖. After one
// step m = (1 − β1) g, so this compares the step's gradient, summed over the ranks, with the single
// process's.
double gradient_difference(const std::string& a_path, const std::string& b_path, std::string& worst) {
  return relative_difference(load_safetensors(a_path), load_safetensors(b_path), nullptr, "optimizer.exp_avg.", worst);
}

// The largest relative difference of the loss columns of two metrics.csv files (same rows) whose
// names start with `split` ("train_", "test_").
double max_loss_difference(const std::string& a_path, const std::string& b_path, const std::string& split) {
  const MetricsTable a = read_metrics_csv(a_path), b = read_metrics_csv(b_path);
  REQUIRE(a.columns == b.columns);
  REQUIRE(a.rows() == b.rows());
  double most = 0.0;
  for (size_t c = 0; c < a.columns.size(); ++c) {
    if (a.columns[c].rfind(split, 0) != 0) continue;
    for (size_t r = 0; r < a.rows(); ++r) {
      const double x = a.values[c][r], y = b.values[c][r];
      most = std::max(most, std::fabs(x - y) / std::max(std::fabs(x), 1e-30));
    }
  }
  return most;
}

// The second run sums the gradients in buckets of 64 values instead of 1 Mi (train_step.cpp's
// testing knob): dozens of sums in flight during each backward sweep instead of one at its end,
// which must not change a bit.
TEST_CASE("mpi: 2 and 4 ranks are each bit-identical to themselves, whatever the gradient buckets") {
  const std::string data = jittered_dataset("mpi_self"), base = temp_dir("mpi_self");
  for (int ranks : {2, 4}) {
    const std::string a = base + "/a" + std::to_string(ranks), b = base + "/b" + std::to_string(ranks);
    train_mpi(ranks, mpi_flags(data, a, 2));
    const Ran small = run_mpi(ranks, mpi_flags(data, b, 2), "QLOSS_TEST_BUCKET_VALUES=64");
    INFO(small.output);
    REQUIRE(small.code == 0);
    CAPTURE(ranks);
    CHECK(bytes_of(a + "/metrics.csv") == bytes_of(b + "/metrics.csv"));
    CHECK(bytes_of(a + "/last.safetensors") == bytes_of(b + "/last.safetensors"));
    CHECK(bytes_of(a + "/best.safetensors") == bytes_of(b + "/best.safetensors"));
  }
  const Ran eval = run_qloss("eval " + base + "/a2 --threads 1");  // an ordinary run folder
  INFO(eval.output);
  CHECK(eval.code == 0);
  CHECK(fs::exists(base + "/a2/eval_test/eval.csv"));
}

// Byte identity with one process is issue #17's phase 2: the sums inside the ops and the GEMMs must
// first split the same way at any shard size. Here the ranks must stay within rounding of the single
// process: the first step's gradient (one step, --stop-after-steps 1: a missing BatchNorm sync, a loss
// scaled by the shard instead of the batch or a shard drawing another shape's uv or points is orders
// larger), and the test losses after one epoch (4 Adam steps).
//
// Not the parameters after the epoch: that comparison is chaotic. Adam's first steps are ±lr
// whatever a gradient's size, so an element whose gradient is rounding noise moves by lr either way,
// and a near-tie (a kNN neighbour, a max over edges) that rounding decides differently sends a
// point's gradient elsewhere. Measured on two machines of the same code (b3678c9): 5.6e-4 of the
// update at R = 2 on an AVX2 EPYC, 0.40 on an AVX-512 one, whose kernels round otherwise.
TEST_CASE("mpi: 2 and 4 ranks differ from one process at the same global batch by rounding only") {
  const std::string data = jittered_dataset("mpi_one"), base = temp_dir("mpi_one");
  auto one_step = [&](int ranks, const std::string& out) {  // exit 130: stopped, its checkpoint saved
    train_mpi(ranks, mpi_flags(data, out, 1) + " --stop-after-steps 1", 130);
  };
  one_step(1, base + "/step1");
  train_mpi(1, mpi_flags(data, base + "/one", 1));
  for (int ranks : {2, 4}) {
    const std::string run = base + "/r" + std::to_string(ranks), step = base + "/step" + std::to_string(ranks);
    one_step(ranks, step);
    std::string worst;
    const double gradient = gradient_difference(base + "/step1/last.safetensors", step + "/last.safetensors", worst);
    train_mpi(ranks, mpi_flags(data, run, 1));
    const double test = max_loss_difference(base + "/one/metrics.csv", run + "/metrics.csv", "test_");
    MESSAGE(ranks, " ranks vs 1 process: the first step's gradient differs by ", gradient, " (largest: ", worst,
            "), the test loss columns after 4 steps by ", test, " (relative)");
    CHECK(gradient < 1e-3);
    CHECK(test < 1e-3);
  }
}

TEST_CASE("mpi: --resume continues with the same or another rank count") {
  const std::string data = jittered_dataset("mpi_resume"), base = temp_dir("mpi_resume");
  train_mpi(2, mpi_flags(data, base + "/whole", 3));  // uninterrupted, 3 epochs on 2 ranks
  train_mpi(2, mpi_flags(data, base + "/two", 2));
  const std::string two_rows = bytes_of(base + "/two/metrics.csv");
  for (int ranks : {2, 1, 4}) {
    const std::string run = base + "/resumed" + std::to_string(ranks);
    fs::copy(base + "/two", run, fs::copy_options::recursive);
    fs::remove(run + "/.lock");
    train_mpi(ranks, "train --resume " + run + " --epochs 3 --threads 1");
    CAPTURE(ranks);
    const std::string rows = bytes_of(run + "/metrics.csv");
    CHECK(rows.substr(0, two_rows.size()) == two_rows);  // epochs 1-2 kept as they were
    CHECK(read_metrics_csv(run + "/metrics.csv").rows() == 3);
    if (ranks == 2) {  // the same rank count: bit-identical to the uninterrupted run
      CHECK(rows == bytes_of(base + "/whole/metrics.csv"));
      CHECK(bytes_of(run + "/last.safetensors") == bytes_of(base + "/whole/last.safetensors"));
    } else {  // another: epoch 3 within rounding of it
      std::string worst;
      CHECK(update_difference(base + "/two/last.safetensors", base + "/whole/last.safetensors",
                              run + "/last.safetensors", worst) < 1e-2);
      CHECK(max_loss_difference(base + "/whole/metrics.csv", run + "/metrics.csv", "train_") < 1e-3);
      CHECK(max_loss_difference(base + "/whole/metrics.csv", run + "/metrics.csv", "test_") < 1e-3);
    }
  }
}

// Rank 1 SIGKILLs itself once epoch 2 is in metrics.csv; rank 0 is SIGKILLed in the middle of its
// 4th atomic write (core/io/atomic_file.h's QLOSS_TEST_CRASH: the first checkpoint, config.json and
// the two CSVs come first, so this is epoch 1's metrics.csv). Either way mpirun ends the job
// non-zero naming the rank, and --resume on 2 ranks ends bit-identical to an uninterrupted run.
TEST_CASE("mpi: a killed rank ends the job non-zero, and --resume continues bit-identically") {
  const std::string data = jittered_dataset("mpi_kill"), base = temp_dir("mpi_kill");
  const int epochs = 12;
  train_mpi(2, mpi_flags(data, base + "/whole", epochs));
  const std::string run1 = base + "/rank1", run0 = base + "/rank0";
  const std::string kill_rank1 =
      "sh -c 'if [ \"$OMPI_COMM_WORLD_RANK\" = 1 ]; then (while [ $(cat " + run1 +
      "/metrics.csv 2>/dev/null | wc -l) -lt 3 ]; do sleep 0.02; done; kill -9 $$) & fi; exec \"$@\"' sh";
  const Ran killed1 = run_mpi(2, mpi_flags(data, run1, epochs), "", kill_rank1);
  const Ran killed0 = run_mpi(2, mpi_flags(data, run0, epochs), "QLOSS_TEST_CRASH=4:20");
  for (const auto& [run, ran, rank] : {std::tuple{run1, killed1, 1}, std::tuple{run0, killed0, 0}}) {
    CAPTURE(rank);
    INFO(ran.output);
    CHECK(ran.code != 0);
    CHECK(ran.output.find("process rank " + std::to_string(rank)) != std::string::npos);
    CHECK(ran.output.find("signal 9") != std::string::npos);
    REQUIRE(fs::exists(run + "/last.safetensors"));
    CHECK(bytes_of(run + "/last.safetensors") != bytes_of(base + "/whole/last.safetensors"));  // it died early
    train_mpi(2, "train --resume " + run + " --threads 1");
    CHECK(bytes_of(run + "/metrics.csv") == bytes_of(base + "/whole/metrics.csv"));
    CHECK(bytes_of(run + "/last.safetensors") == bytes_of(base + "/whole/last.safetensors"));
  }
}

TEST_CASE("mpi: a batch the ranks do not divide is a usage error") {
  const std::string data = jittered_dataset("mpi_usage"), base = temp_dir("mpi_usage");
  std::string flags = mpi_flags(data, base + "/run", 1);
  flags.replace(flags.find("--batch 4"), 9, "--batch 6");
  const Ran r = run_mpi(4, flags);
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK(r.output.find("--batch 6 is not a multiple of the 4 ranks") != std::string::npos);
  CHECK(r.output.find("usage: qloss train") != std::string::npos);
  CHECK(!fs::exists(base + "/run/last.safetensors"));
}

}  // namespace qloss::test
