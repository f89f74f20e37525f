// text_cursor.h: whitespace-separated tokens of a text file in memory, with line numbers.
//
// The ASCII readers (OFF, ASCII PLY, ASCII STL) walk their file with one TextCursor. Every
// error it raises starts with "path:line:" for the line of the token at fault, and says what
// was expected and what was found.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"

namespace qloss {

// Parse all of `token` as a number (a leading '+' is allowed). False when it is not one or is
// out of range; "nan" and "inf" parse (callers decide whether they are allowed).
bool parse_double(std::string_view token, double& x);
bool parse_int64(std::string_view token, int64_t& x);

struct TextCursor {
  std::string_view text;  // the whole file
  std::string path;       // for messages
  char comment = '\0';    // when set, this character starts a comment that runs to the line end
  size_t pos = 0;         // next byte to read
  int64_t line = 1;       // line of pos (1-based)
  int64_t token_line = 1; // line of the last token returned: where errors point

  // True when only whitespace (and comments) remain.
  bool at_end();
  // The next token, or "" at the end of the text.
  std::string_view token();
  // The rest of the current line without its line break, then moves to the next line.
  std::string_view rest_of_line();
  // Moves to the start of the next line (drops what is left of this one).
  void skip_line();

  // The next token as a finite number; fails naming `what` otherwise.
  double number(std::string_view what);
  // The next token as an integer in [lo, hi]; fails naming `what` otherwise.
  int64_t integer(std::string_view what, int64_t lo, int64_t hi);
  // The next token must be `word` (ASCII case-insensitive).
  void expect(std::string_view word);

  size_t remaining() const { return text.size() - pos; }

  template <class... Args>
  [[noreturn]] void fail(const Args&... args) const {
    qloss::fail(path, ":", token_line, ": ", args...);
  }

 private:
  void skip_space();
};

// How a token appears in a message: quoted and shortened, or "the end of the file".
std::string quoted(std::string_view token);

}  // namespace qloss
