// main.cpp: the `qloss` command — finds the subcommand and runs it.
//
// Exit codes: 0 success, 1 failure (the message says why), 2 usage error (the
// message is followed by the usage line).
#include <malloc.h>

#include <cstdio>
#include <string>

#include "core/error.h"
#include "tools/cli.h"
#include "tools/commands.h"

namespace {

using qloss::Command;

const Command* const kCommands[] = {&qloss::kPrepCommand, &qloss::kTrainCommand, &qloss::kEvalCommand,
                                     &qloss::kReconstructCommand, &qloss::kExperimentCommand, &qloss::kEmbedCommand,
                                     &qloss::kNearestCommand, &qloss::kInterpolateCommand, &qloss::kBenchCommand,
                                     &qloss::kRenderCommand};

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
      "Exit codes: 0 success, 1 failure, 2 usage error.\n");
}

int usage_error(const std::string& message, const char* usage) {
  std::fprintf(stderr, "qloss: %s\n%s\n", message.c_str(), usage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // Keep freed memory for reuse instead of returning large blocks to the kernel: every training
  // step allocates the same large activations again, and fresh pages cost a page fault each
  // (measured: more than half of a lite training step went to faults and zeroing without this).
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  if (argc < 2) return usage_error("no command given (try 'qloss --help')", kUsage);
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help" || cmd == "--version" || cmd == "version") {
    if (argc > 2) return usage_error("'" + cmd + "' takes no arguments", kUsage);
    if (cmd.find("version") != std::string::npos)
      std::printf("qloss %s\n", QLOSS_VERSION);
    else
      print_help();
    return 0;
  }
  for (const Command* c : kCommands) {
    if (cmd != c->name) continue;
    try {
      return c->run(argc, argv);
    } catch (const qloss::UsageError& e) {
      return usage_error(std::string(c->name) + ": " + e.what(), c->usage);
    } catch (const qloss::Error& e) {
      std::fprintf(stderr, "qloss %s: %s\n", c->name, e.what());
      return 1;
    } catch (const std::exception& e) {  // e.g. a std::filesystem error not yet turned into an Error
      std::fprintf(stderr, "qloss %s: %s\n", c->name, e.what());
      return 1;
    }
  }
  if (!cmd.empty() && cmd[0] == '-') return usage_error("unknown option '" + cmd + "'", kUsage);
  return usage_error("unknown command '" + cmd + "'", kUsage);
}
