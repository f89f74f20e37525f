// mpi_main.cpp: `qloss-mpi`, the data-parallel build of `qloss train` (and `qloss bench`), run under
// mpirun or srun:
//   mpirun -n R qloss-mpi train --data DIR --batch B ... --out RUN
//   mpirun -n R qloss-mpi bench --preset lite --batch B ...
// Each rank installs the MPI communicator (mpi_comm.h) as core/batch_comm.h's batch_comm() and runs
// the ordinary command, which then shards every batch over the ranks (tools/train/trainer.cpp,
// tools/bench.cpp).
//
// Exit codes as qloss's: 0 success, 1 failure, 2 usage error, 128 + the signal when Ctrl-C, SIGTERM
// or SIGUSR1 to any rank stopped training (every rank after the same step; a checkpoint was written:
// tools/train/trainer.h). A rank that fails prints its message (rank 0 as qloss does; the others with their rank;
// usage errors, the same on every rank, by rank 0 alone) and ends the whole job with
// MPI_Abort(code): the other ranks may be waiting in a sum that would never complete. A rank that
// dies (killed, crashed) is mpirun's to report: it ends the job with a non-zero status and names
// the rank; --resume continues from the last checkpoint.
#include <malloc.h>
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <iterator>
#include <string>
#include <thread>

#include "tools/commands.h"
#include "tools/mpi/mpi_comm.h"
#include "tools/train/stop_signals.h"
#include "tools/train/trainer.h"

namespace {

using qloss::Command;

const Command* const kCommands[] = {&qloss::kTrainCommand, &qloss::kBenchCommand};

const char* kUsage = "usage: mpirun -n R qloss-mpi [--help] [--version] train|bench [<args>]";

void print_help() {
  std::printf(
      "qloss-mpi — data-parallel training of qloss over MPI (Open MPI's mpirun, or Slurm's srun).\n\n%s\n\n"
      "  mpirun -n R qloss-mpi train --data DIR --batch B [qloss train's flags] --out RUN_DIR\n"
      "  mpirun -n R qloss-mpi train --resume RUN_DIR      (any R, also 1, or qloss train --resume)\n"
      "  mpirun -n R qloss-mpi bench --preset lite --batch B --threads T   (adds communication time, bytes)\n\n"
      "Each of the R ranks trains on its shard of every global batch of --batch B shapes, in the order\n"
      "and with the random draws of the single-process run. BatchNorm's statistics, the loss and the\n"
      "gradients are sums of per-shape partials in one fixed tree; each rank's shard is a subtree of it,\n"
      "and the ranks add their partials in the tree's order. So every rank makes the same Adam update,\n"
      "and the run is byte-identical to the single-process run (checkpoints, metrics.csv) at any R and\n"
      "any B, an epoch's short last batch included (between machines whose processors round alike:\n"
      "README, \"Training on several machines\"). The shards are equal when R is a power of two\n"
      "dividing B; else the largest is under twice B / R (B = 16 over 3 ranks: 4, 4 and 8 shapes), and\n"
      "the step waits for it. A rank left without shapes (B < R, e.g. an epoch's last batch) repeats\n"
      "one, left out of the sums. Rank 0 says at start, in one line, when shards are unequal or a rank\n"
      "is left idle. Rank 0 writes RUN_DIR (checkpoints, metrics.csv, the progress line) and evaluates\n"
      "the test split alone; DIR and RUN_DIR must be readable by every rank. Give each rank --threads T\n"
      "(e.g. cores per rank).\n\n"
      "Options:\n"
      "  -h, --help      show this help and exit\n"
      "  --version       print the version and exit\n\n"
      "Commands:\n",
      kUsage);
  for (const Command* c : kCommands) std::printf("  %-14s  %s\n", c->name, c->summary);
  std::printf("\nA SIGTERM or SIGUSR1 (Slurm's scancel, time limit, --signal) or SIGINT to any rank stops every\n"
              "rank after the same step; rank 0 saves the checkpoint. Open MPI's mpirun forwards SIGUSR1 to the\n"
              "ranks; SIGTERM or Ctrl-C to mpirun becomes SIGTERM to them and SIGKILL 1 s later (more time:\n"
              "mpirun --mca odls_base_sigkill_timeout 120; docs/mpi.md).\n"
              "Exit codes: 0 success, 1 failure, 2 usage error, 130 / 143 / 138 stopped by SIGINT / SIGTERM /\n"
              "SIGUSR1 (resumable); a failing or dying rank ends the job (non-zero) with its message.\n");
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_MAX, 0);  // as qloss's main.cpp: keep freed memory for the next step
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);  // MPI from the main thread only
  int code = 0;
  {
    qloss::MpiBatchComm comm(MPI_COMM_WORLD);
    qloss::set_batch_comm(&comm);
    if (comm.rank() != 0 && !std::freopen("/dev/null", "w", stdout)) return 1;  // one --help, not R
    // Messages as qloss's (rank 0), or with the rank (the others); usage errors, the same on
    // every rank, by rank 0 alone.
    const std::string who = comm.rank() == 0 ? "qloss-mpi" : "qloss-mpi (rank " + std::to_string(comm.rank()) + ")";
    code = qloss::run_command(argc, argv, kCommands, int(std::size(kCommands)),
                              {"qloss-mpi", kUsage, print_help, who, comm.rank() == 0,
                               " (qloss-mpi runs: train, bench)"});
    qloss::set_batch_comm(nullptr);
  }
  std::fflush(stdout);
  std::fflush(stderr);
  if (code != 0 && !qloss::stopped_by_signal(code)) {  // end the job: the other ranks may be waiting in a sum
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    // Rank 0 first: a usage error comes on every rank at once, and simultaneous aborts garble
    // mpirun's report; a failure on one rank alone still ends the job a moment later.
    if (rank != 0) std::this_thread::sleep_for(std::chrono::seconds(1));
    MPI_Abort(MPI_COMM_WORLD, code);
  }
  MPI_Finalize();
  return code;
}
