// main.cpp: the `qloss` command — finds the subcommand and runs it.
//
// Exit codes (STYLE habit 11): 0 success, 1 failure (the message says why), 2 usage error (the
// message is followed by the usage line).
#include <cstdio>
#include <string>

#include "core/error.h"
#include "tools/cli.h"
#include "tools/commands.h"

namespace {

using qloss::Command;

const Command* const kCommands[] = {&qloss::kBenchCommand};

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
      "\nStill being built: prep, train, eval, reconstruct, render. This release holds the engine\n"
      "(tensors with reverse-mode autodiff, layers, BatchNorm, Adam, safetensors checkpoints) and\n"
      "the losses (Chamfer, quadric, surface, normal, L1). Run the tests with tools/test.sh.\n\n"
      "Exit codes: 0 success, 1 failure, 2 usage error.\n");
}

int usage_error(const std::string& message, const char* usage) {
  std::fprintf(stderr, "qloss: %s\n%s\n", message.c_str(), usage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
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
    }
  }
  if (!cmd.empty() && cmd[0] == '-') return usage_error("unknown option '" + cmd + "'", kUsage);
  return usage_error("unknown command '" + cmd + "'", kUsage);
}
