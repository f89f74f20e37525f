// cli.h: command-line parsing shared by every subcommand of `qloss`.
//
// A subcommand reads its options by name (with defaults and ranges) and then calls finish(),
// which refuses anything left over. Bad input throws UsageError: main() prints the message and
// the subcommand's usage line and exits with code 2. UsageError is core/error.h's.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/kernels.h"

namespace qloss {

class Args {
 public:
  // argv[first..] are the subcommand's words; "--name value" and "--name=value" both work.
  Args(int argc, char** argv, int first);

  bool help() const { return help_; }  // -h or --help was given
  bool flag(const std::string& name);  // --name (no value)
  std::string text(const std::string& name, const std::string& fallback);
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  int64_t integer(const std::string& name, int64_t fallback, int64_t lo, int64_t hi);
  double real(const std::string& name, double fallback, double lo, double hi);
  std::vector<std::string> positional() const { return positional_; }
  void finish() const;  // throws UsageError for options that no one asked for

 private:
  std::map<std::string, std::string> values_;  // --name -> value ("" for a bare flag)
  std::map<std::string, bool> used_;
  std::vector<std::string> positional_;
  bool help_ = false;
};

// --kernels plain|fast (default fast): the tier that computes the model (core/kernels.h).
Kernels kernels_flag(Args& a);

// "A,B,C" -> {"A", "B", "C"}: a flag's comma-separated list; an empty item is a usage error naming
// `flag`.
std::vector<std::string> comma_list(const std::string& text, const char* flag);
}  // namespace qloss
