// main.cpp: the `qloss` command — finds the subcommand and runs it.
//
// Exit codes: 0 success, 1 failure (the message says why), 2 usage error (the
// message is followed by the usage line); 128 + the signal when one stopped train
// (tools/train/trainer.h).
#include <malloc.h>

#include <cstdio>
#include <iterator>

#include "tools/commands.h"

namespace {

using qloss::Command;

const Command* const kCommands[] = {&qloss::kPrepCommand, &qloss::kTrainCommand, &qloss::kEvalCommand,
                                     &qloss::kReconstructCommand, &qloss::kExperimentCommand, &qloss::kEmbedCommand,
                                     &qloss::kNearestCommand, &qloss::kInterpolateCommand, &qloss::kExportCommand, &qloss::kBenchCommand,
                                     &qloss::kRenderCommand, &qloss::kReportCommand};

const char* kUsage = "usage: qloss [--help] [--version] <command> [<args>]";

void print_help() {
  std::printf(
      "qloss — train and study point-cloud auto-encoders of CAD meshes with the quadric loss\n"
      "(Agarwal, Yoon, Gopi: \"Learning Embedding of 3D models with Quadric Loss\", BMVC 2019),\n"
      "on the CPU, deterministically.\n\n%s\n\n"
      "Options:\n"
      "  -h, --help      show this help and exit\n"
      "  --version       print the version and exit\n\n"
      "Commands (qloss <command> --help for each):\n",
      kUsage);
  for (const Command* c : kCommands) std::printf("  %-14s  %s\n", c->name, c->summary);
  std::printf(
      "\nA first run: tools/demo.sh (prepares the bundled parts, trains, evaluates, writes a report).\n"
      "Results are bitwise identical for the same seed and binary, at any --threads.\n\n"
      "Exit codes: 0 success, 1 failure, 2 usage error; 130 / 143 / 138 when Ctrl-C / SIGTERM / SIGUSR1\n"
      "stopped train (a checkpoint saved: --resume continues it).\n");
}

}  // namespace

int main(int argc, char** argv) {
  // Keep freed memory for reuse instead of returning large blocks to the kernel: every training
  // step allocates the same large activations again, and fresh pages cost a page fault each
  // (measured: more than half of a lite training step went to faults and zeroing without this).
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  return qloss::run_command(argc, argv, kCommands, int(std::size(kCommands)),
                            {"qloss", kUsage, print_help, "qloss", true, ""});
}
