// commands.h: one entry point per subcommand of `qloss`, each in its own file.
// Each takes main's argc/argv (argv[1] is the subcommand) and returns the exit code; it throws
// UsageError (exit 2: main prints the message and the command's usage line) or qloss::Error
// (exit 1: main prints the message).
#pragma once
#include <string>

namespace qloss {

struct Command {
  const char* name;
  const char* usage;    // one line, "usage: qloss NAME ..."
  const char* summary;  // for `qloss --help`
  int (*run)(int argc, char** argv);
};

extern const Command kPrepCommand;
extern const Command kBenchCommand;
extern const Command kTrainCommand;
extern const Command kRenderCommand;
extern const Command kEvalCommand;
extern const Command kReconstructCommand;
extern const Command kExperimentCommand;
extern const Command kEmbedCommand;
extern const Command kNearestCommand;
extern const Command kInterpolateCommand;
extern const Command kExportCommand;
extern const Command kReportCommand;

// What the shared dispatcher (run_command) needs to know of the binary it runs in.
struct Program {
  const char* name;   // "qloss": the prefix of usage errors and the --version line
  const char* usage;  // the binary's usage line
  void (*help)();     // prints --help
  std::string who;    // the prefix of a command's failure: "qloss", "qloss-mpi (rank 1)"
  bool print_usage_errors = true;  // false: a usage error only sets the exit code (qloss-mpi's ranks > 0)
  std::string unknown_hint;        // appended to "unknown command 'X'"
};

// main() of qloss and qloss-mpi: argv[1] is --help / --version or the name of one of `commands`,
// which runs with its errors turned into exit codes — 2 after the message and the usage line
// (UsageError, bad arguments), 1 after the message (any other exception).
int run_command(int argc, char** argv, const Command* const* commands, int count, const Program& program);

}  // namespace qloss
