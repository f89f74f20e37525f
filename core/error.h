// error.h: qloss's two error types and the checks that throw them.
//
// Every failure that a user can cause (bad shapes, bad files) throws qloss::Error with a message
// that says what was expected and what was found; a bad command line throws UsageError. Never throw inside an OpenMP region:
// validate first, then run the parallel loop.
#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

namespace qloss {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A bad command line or an input the command cannot take (a data folder without samples, ...):
// `qloss` prints the message and the subcommand's usage line and exits with code 2. Libraries
// throw it too, for inputs a user chose.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Concatenate the arguments with operator<< and throw them as one Error.
template <class... Args>
[[noreturn]] void fail(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  throw Error(s.str());
}

}  // namespace qloss

// QLOSS_CHECK(cond, "message parts", value, ...): throw qloss::Error unless cond holds.
#define QLOSS_CHECK(cond, ...)                \
  do {                                        \
    if (!(cond)) ::qloss::fail(__VA_ARGS__);  \
  } while (0)
