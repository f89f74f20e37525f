// commands.cpp: run_command, the dispatch qloss and qloss-mpi share (commands.h).
#include "tools/commands.h"

#include <cstdio>
#include <exception>

#include "core/error.h"

namespace qloss {

int run_command(int argc, char** argv, const Command* const* commands, int count, const Program& program) {
  auto usage_error = [&](const std::string& message, const char* usage) {
    if (program.print_usage_errors) std::fprintf(stderr, "%s: %s\n%s\n", program.name, message.c_str(), usage);
    return 2;
  };
  if (argc < 2)
    return usage_error(std::string("no command given (try '") + program.name + " --help')", program.usage);
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help" || cmd == "--version" || cmd == "version") {
    if (argc > 2) return usage_error("'" + cmd + "' takes no arguments", program.usage);
    if (cmd.find("version") != std::string::npos)
      std::printf("%s %s\n", program.name, QLOSS_VERSION);
    else
      program.help();
    return 0;
  }
  for (int i = 0; i < count; ++i) {
    const Command* c = commands[i];
    if (cmd != c->name) continue;
    try {
      return c->run(argc, argv);
    } catch (const UsageError& e) {
      return usage_error(std::string(c->name) + ": " + e.what(), c->usage);
    } catch (const std::exception& e) {  // qloss::Error, or e.g. a std::filesystem error not yet turned into one
      std::fprintf(stderr, "%s %s: %s\n", program.who.c_str(), c->name, e.what());
      return 1;
    }
  }
  if (!cmd.empty() && cmd[0] == '-') return usage_error("unknown option '" + cmd + "'", program.usage);
  return usage_error("unknown command '" + cmd + "'" + program.unknown_hint, program.usage);
}

}  // namespace qloss
