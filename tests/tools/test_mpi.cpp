// test_mpi.cpp: qloss-mpi under mpirun (issue #17, loopback, --oversubscribe) on the tiny setup of
// tiny_dataset.h: R = 1, 2 and 4 ranks byte-identical to one process at the same global batch
// (checkpoints and metrics.csv), whatever the gradient buckets; --resume across rank counts, also
// byte-identical; any rank count and any batch (15 and 16 shapes, batches of 4, 6 and 12, R = 1 to
// 4), also byte-identical; a killed rank; SIGTERM to one rank or to all.
// Registered only when qloss-mpi is built (tests/tools/CMakeLists.txt).
#include <doctest/doctest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <sstream>
#include <tuple>

#include "tests/tools/run_qloss.h"
#include "tests/tools/tiny_dataset.h"
#include "tools/render/metrics_csv.h"

namespace qloss::test {

namespace fs = std::filesystem;

// Open MPI refuses root unless told (CI runs as root); one thread per rank.
const char* const kMpiEnv = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1";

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
  return run_shell(std::string(kMpiEnv) + " " + env + " exec " + shell_quoted(QLOSS_MPIRUN) + " --oversubscribe -n " +
                   std::to_string(ranks) + exports + " " + wrapper + " " + shell_quoted(QLOSS_MPI_BINARY) + " " + args);
}

void train_mpi(int ranks, const std::string& args) {
  const Ran r = ranks == 1 ? run_qloss(args) : run_mpi(ranks, args);
  INFO(r.output);
  REQUIRE(r.code == 0);
}

// The same run — 2 epochs of 4 steps, each followed by rank 0's test pass — in one process and on
// 1, 2 and 4 ranks of qloss-mpi: every sum over the batch's shapes is a tree of per-shape partials
// (core/tree_sum.h), which the ranks finish across themselves in the same tree, so the files are
// the same bytes. A 4-rank run summing the gradients in buckets of 64 values instead of 1 Mi
// (train_step.cpp's testing knob: dozens of sums in flight during each backward sweep instead of
// one at its end) must not change a bit either.
TEST_CASE("mpi: 1, 2 and 4 ranks are byte-identical to one process at the same global batch") {
  const std::string data = tiny_dataset("mpi_one"), base = temp_dir("mpi_one");
  train_mpi(1, mpi_flags(data, base + "/one", 2));
  auto same_as_one = [&](const std::string& run) {
    CHECK(bytes_of(run + "/metrics.csv") == bytes_of(base + "/one/metrics.csv"));
    CHECK(bytes_of(run + "/last.safetensors") == bytes_of(base + "/one/last.safetensors"));
  };
  for (int ranks : {1, 2, 4}) {
    CAPTURE(ranks);
    const std::string run = base + "/r" + std::to_string(ranks);
    const Ran r = run_mpi(ranks, mpi_flags(data, run, 2));  // qloss-mpi, also at R = 1
    INFO(r.output);
    REQUIRE(r.code == 0);
    same_as_one(run);
  }
  const Ran small = run_mpi(4, mpi_flags(data, base + "/buckets", 2), "QLOSS_TEST_BUCKET_VALUES=64");
  INFO(small.output);
  REQUIRE(small.code == 0);
  same_as_one(base + "/buckets");
  const Ran eval = run_qloss("eval " + base + "/r2 --threads 1");  // an ordinary run folder
  INFO(eval.output);
  CHECK(eval.code == 0);
  CHECK(fs::exists(base + "/r2/eval_test/eval.csv"));
}

TEST_CASE("mpi: --resume continues with the same or another rank count") {
  const std::string data = tiny_dataset("mpi_resume"), base = temp_dir("mpi_resume");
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
    // Any rank count (one process included): byte-identical to the uninterrupted run.
    CHECK(rows == bytes_of(base + "/whole/metrics.csv"));
    CHECK(bytes_of(run + "/last.safetensors") == bytes_of(base + "/whole/last.safetensors"));
  }
}

// Rank 1 SIGKILLs itself once epoch 2 is in metrics.csv; rank 0 is SIGKILLed in the middle of its
// 4th atomic write (core/io/atomic_file.h's QLOSS_TEST_CRASH: the first checkpoint, config.json and
// the two CSVs come first, so this is epoch 1's metrics.csv). Either way mpirun ends the job
// non-zero naming the rank, and --resume on 2 ranks ends bit-identical to an uninterrupted run.
TEST_CASE("mpi: a killed rank ends the job non-zero, and --resume continues bit-identically") {
  const std::string data = tiny_dataset("mpi_kill"), base = temp_dir("mpi_kill");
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

// SIGTERM (Slurm's scancel or time limit signals every task; a preemption may reach one) to rank 1
// alone, then to both ranks, from outside once epoch 1 is in metrics.csv: every rank stops after
// the same step (a rank that went on would wait forever in the next step's sums), rank 0 saves and
// says how to continue, the job exits 143; --resume on 1 rank and on 2 continues to the bytes of
// one process never interrupted.
TEST_CASE("mpi: SIGTERM to one rank or to all stops every rank after the same step, and --resume is bit-identical") {
  const std::string data = tiny_dataset("mpi_term"), base = temp_dir("mpi_term");
  int64_t epochs = 0;
  for (const std::string rank : {"1", "all"}) {
    CAPTURE(rank);
    const std::string run = base + "/rank_" + rank;
    const Ran r = run_mpi(2, mpi_flags(data, run, 1000), "", signal_wrapper("TERM", 2, run, rank));
    INFO(r.output);
    CHECK(r.code == 128 + SIGTERM);
    CHECK(r.output.find("SIGTERM: saved " + run + "/last.safetensors; continue with: qloss train --resume " + run +
                        " (or on any number of ranks R: mpirun -n R qloss-mpi train --resume " + run + ")") !=
          std::string::npos);
    epochs = std::max(epochs, checkpoint_epoch(run) + 1);
  }
  train_mpi(1, mpi_flags(data, base + "/whole", int(epochs)));
  for (const auto& [rank, ranks] : {std::pair{"1", 1}, std::pair{"all", 2}}) {
    CAPTURE(ranks);
    const std::string run = base + "/rank_" + rank;
    train_mpi(ranks, "train --resume " + run + " --threads 1 --epochs " + std::to_string(epochs));
    CHECK(bytes_of(run + "/metrics.csv") == bytes_of(base + "/whole/metrics.csv"));
    CHECK(bytes_of(run + "/last.safetensors") == bytes_of(base + "/whole/last.safetensors"));
  }
}

// Any rank count, any batch: 15 and 16 training shapes (no augmentation) in batches of 4, 6 and 12,
// so that full batches and an epoch's short last batch (3 or 4 shapes; fewer than 4 ranks at 3)
// are sharded over 1 to 4 ranks as nodes of the batch's sum tree (tools/train/shard.h: 16 over 3
// ranks is 4, 4 and 8). Every run, one epoch with its test pass, is byte-identical to one
// process's; rank 0 says in one line when shards are unequal, and not when they are equal.
TEST_CASE("mpi: any rank count and any batch, the short last one included, are byte-identical to one process") {
  for (int shapes : {15, 16}) {
    const std::string data = tiny_dataset("mpi_any" + std::to_string(shapes), shapes);
    const std::string base = temp_dir("mpi_any" + std::to_string(shapes));
    for (int batch : {4, 6, 12}) {
      const std::string flags = "train --data " + data + " --epochs 1 --preset lite --k 4 --latent 16 --patches 4"
                                " --points 24 --loss chamfer=1,quadric=1,l1=0.1 --encoder-points 12 --lr 1e-3"
                                " --seed 7 --threads 1 --batch " + std::to_string(batch) + " --out ";
      const std::string one = base + "/one" + std::to_string(batch);
      train_mpi(1, flags + one);
      for (int ranks : {1, 2, 3, 4}) {
        CAPTURE(shapes);
        CAPTURE(batch);
        CAPTURE(ranks);
        const std::string run = base + "/b" + std::to_string(batch) + "r" + std::to_string(ranks);
        const Ran r = run_mpi(ranks, flags + run);
        INFO(r.output);
        REQUIRE(r.code == 0);
        CHECK(bytes_of(run + "/metrics.csv") == bytes_of(one + "/metrics.csv"));
        CHECK(bytes_of(run + "/last.safetensors") == bytes_of(one + "/last.safetensors"));
        // Unequal: 3 ranks always; 4 ranks on a last batch of 3 (15 shapes), or a batch of 6.
        const bool unequal = ranks == 3 || (ranks == 4 && (shapes == 15 || batch == 6));
        CHECK((r.output.find("qloss-mpi: " + std::to_string(ranks) + " ranks, ") != std::string::npos) == unequal);
      }
    }
  }
}

}  // namespace qloss::test
