// text_cursor.cpp: tokens with line numbers (see text_cursor.h).
#include "geometry/text_cursor.h"

#include <charconv>
#include <cmath>

namespace qloss {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

bool ascii_iequal(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

// from_chars rejects a leading '+'; files use it now and then.
std::string_view without_plus(std::string_view token) {
  return token.size() > 1 && token[0] == '+' && token[1] != '-' ? token.substr(1) : token;
}

template <class T>
bool parse_all(std::string_view token, T& x) {
  token = without_plus(token);
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, x);
  return ec == std::errc() && ptr == end && !token.empty();
}

}  // namespace

bool parse_double(std::string_view token, double& x) { return parse_all(token, x); }
bool parse_int64(std::string_view token, int64_t& x) { return parse_all(token, x); }

std::string quoted(std::string_view token) {
  if (token.empty()) return "the end of the file";
  constexpr size_t kShown = 40;
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a known false alarm) on
  // "literal" + std::string.
  std::string s = "'";
  s += token.substr(0, kShown);
  s += token.size() > kShown ? "...'" : "'";
  return s;
}

void TextCursor::skip_space() {
  while (pos < text.size()) {
    const char c = text[pos];
    if (c == '\n') {
      ++line;
      ++pos;
    } else if (is_space(c)) {
      ++pos;
    } else if (comment != '\0' && c == comment) {
      while (pos < text.size() && text[pos] != '\n') ++pos;
    } else {
      return;
    }
  }
}

bool TextCursor::at_end() {
  skip_space();
  return pos == text.size();
}

std::string_view TextCursor::token() {
  skip_space();
  token_line = line;
  const size_t begin = pos;
  while (pos < text.size() && !is_space(text[pos]) && !(comment != '\0' && text[pos] == comment)) ++pos;
  return text.substr(begin, pos - begin);
}

std::string_view TextCursor::rest_of_line() {
  token_line = line;
  const size_t begin = pos;
  size_t end = text.find('\n', pos);
  if (end == std::string_view::npos) end = text.size();
  pos = end < text.size() ? end + 1 : end;
  if (end < text.size()) ++line;
  std::string_view rest = text.substr(begin, end - begin);
  if (!rest.empty() && rest.back() == '\r') rest.remove_suffix(1);
  return rest;
}

void TextCursor::skip_line() { rest_of_line(); }

double TextCursor::number(std::string_view what) {
  const std::string_view t = token();
  double x = 0.0;
  if (!parse_double(t, x)) fail("expected ", what, " (a number), found ", quoted(t));
  if (!std::isfinite(x)) fail("expected ", what, " to be finite, found ", quoted(t));
  return x;
}

int64_t TextCursor::integer(std::string_view what, int64_t lo, int64_t hi) {
  const std::string_view t = token();
  int64_t x = 0;
  if (!parse_int64(t, x)) fail("expected ", what, " (an integer), found ", quoted(t));
  if (x < lo || x > hi) fail("expected ", what, " in [", lo, ", ", hi, "], found ", x);
  return x;
}

void TextCursor::expect(std::string_view word) {
  const std::string_view t = token();
  if (!ascii_iequal(t, word)) fail("expected '", word, "', found ", quoted(t));
}

}  // namespace qloss
