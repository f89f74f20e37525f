// main.cpp: the `qloss` command — parses the subcommand and dispatches to its file.
//
// Exit codes (STYLE habit 11): 0 success, 1 failure (the message says why), 2 usage error (the
// message is followed by the usage line).
#include <cstdio>
#include <cstring>
#include <string>

#include "core/error.h"

namespace {

const char* kUsage = "usage: qloss [--help] [--version] <command> [<args>]";

const char* kHelp =
    "qloss — train and study point-cloud auto-encoders of CAD meshes with the quadric loss\n"
    "(Agarwal, Yoon, Gopi: \"Learning Embedding of 3D models with Quadric Loss\", BMVC 2019),\n"
    "on the CPU, deterministically.\n"
    "\n"
    "%s\n"
    "\n"
    "Options:\n"
    "  -h, --help      show this help and exit\n"
    "  --version       print the version and exit\n"
    "\n"
    "Commands:\n"
    "  version         print the version (same as --version)\n"
    "  help            show this help\n"
    "\n"
    "The training commands (prep, train, eval, reconstruct, render, bench) are being built; this\n"
    "release holds the engine: tensors with reverse-mode autodiff (core/), layers, BatchNorm, Adam\n"
    "and safetensors checkpoints (nn/). Run the tests with tools/test.sh.\n"
    "\n"
    "Exit codes: 0 success, 1 failure, 2 usage error.\n";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "qloss: %s\n%s\n", message.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage_error("no command given (try 'qloss --help')");
  const std::string cmd = argv[1];
  try {
    if (cmd == "-h" || cmd == "--help" || cmd == "help") {
      if (argc > 2) return usage_error("'" + cmd + "' takes no arguments");
      std::printf(kHelp, kUsage);
      return 0;
    }
    if (cmd == "--version" || cmd == "version") {
      if (argc > 2) return usage_error("'" + cmd + "' takes no arguments");
      std::printf("qloss %s\n", QLOSS_VERSION);
      return 0;
    }
    if (!cmd.empty() && cmd[0] == '-') return usage_error("unknown option '" + cmd + "'");
    return usage_error("unknown command '" + cmd + "'");
  } catch (const qloss::Error& e) {
    std::fprintf(stderr, "qloss: %s\n", e.what());
    return 1;
  }
}
