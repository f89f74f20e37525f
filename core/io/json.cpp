// json.cpp: the Json value, a recursive-descent parser for RFC 8259 and the writer.
//
// Strictness follows the RFC grammar exactly: no comments, no trailing commas, no leading zeros,
// no raw control characters in strings, \uXXXX escapes with surrogate pairs decoded to UTF-8,
// raw bytes checked against the UTF-8 grammar (RFC 3629 table 3-7, no overlongs or surrogates),
// and duplicate object keys refused (the RFC leaves them undefined; we never want them).
#include "core/io/json.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

#include "core/error.h"

namespace qloss {

const char* json_type_name(Json::Type t) {
  switch (t) {
    case Json::Type::null: return "null";
    case Json::Type::boolean: return "a bool";
    case Json::Type::number: return "a number";
    case Json::Type::string: return "a string";
    case Json::Type::array: return "an array";
    case Json::Type::object: return "an object";
  }
  return "?";
}

// ---- the value ----

Json Json::boolean(bool b) {
  Json v(Type::boolean);
  v.bool_ = b;
  return v;
}

Json Json::integer(int64_t x) { return Json(Type::number, std::to_string(x)); }

Json Json::number(double x) {
  QLOSS_CHECK(std::isfinite(x), "JSON: cannot represent the number ", x, " (only finite numbers)");
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that reads back as x
  return Json(Type::number, std::string(buf, r.ptr));
}

Json Json::string(std::string s) { return Json(Type::string, std::move(s)); }
Json Json::array() { return Json(Type::array); }
Json Json::object() { return Json(Type::object); }

void Json::expect(Type t) const {
  QLOSS_CHECK(type_ == t, "JSON: expected ", json_type_name(t), ", found ", json_type_name(type_));
}

bool Json::as_bool() const {
  expect(Type::boolean);
  return bool_;
}

int64_t Json::as_int64() const {
  expect(Type::number);
  QLOSS_CHECK(text_.find_first_of(".eE") == std::string::npos, "JSON: expected an integer, found ",
              text_);
  int64_t x = 0;
  auto r = std::from_chars(text_.data(), text_.data() + text_.size(), x);
  QLOSS_CHECK(r.ec == std::errc(), "JSON: integer ", text_, " is out of the int64 range");
  return x;
}

double Json::as_double() const {
  expect(Type::number);
  double x = 0;
  auto r = std::from_chars(text_.data(), text_.data() + text_.size(), x);
  QLOSS_CHECK(r.ec == std::errc(), "JSON: number ", text_, " is out of the double range");
  return x;
}

const std::string& Json::as_string() const {
  expect(Type::string);
  return text_;
}

const std::string& Json::number_text() const {
  expect(Type::number);
  return text_;
}

const std::vector<Json>& Json::as_array() const {
  expect(Type::array);
  return items_;
}

const std::vector<std::pair<std::string, Json>>& Json::as_object() const {
  expect(Type::object);
  return members_;
}

const Json* Json::find(const std::string& key) const {
  for (const auto& [k, v] : as_object())
    if (k == key) return &v;
  return nullptr;
}

const Json& Json::at(const std::string& key) const {
  const Json* v = find(key);
  QLOSS_CHECK(v, "JSON: missing key '", key, "'");
  return *v;
}

Json& Json::set(const std::string& key, Json value) {
  expect(Type::object);
  for (auto& [k, v] : members_)
    if (k == key) {
      v = std::move(value);
      return *this;
    }
  members_.emplace_back(key, std::move(value));
  return *this;
}

Json& Json::push_back(Json value) {
  expect(Type::array);
  items_.push_back(std::move(value));
  return *this;
}

// ---- UTF-8 ----

// Length of the valid UTF-8 sequence starting at s[i], or 0 if there is none (truncated,
// overlong, a UTF-16 surrogate, or above U+10FFFF). The ranges are RFC 3629 section 4.
static size_t utf8_sequence_length(std::string_view s, size_t i) {
  const unsigned char b0 = s[i];
  if (b0 < 0x80) return 1;
  if (b0 < 0xC2) return 0;  // a continuation byte, or an overlong C0/C1 lead
  const size_t n = b0 < 0xE0 ? 2 : b0 < 0xF0 ? 3 : b0 < 0xF5 ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (b0 == 0xE0) lo = 0xA0;           // overlong 3-byte
  if (b0 == 0xED) hi = 0x9F;           // U+D800..U+DFFF
  if (b0 == 0xF0) lo = 0x90;           // overlong 4-byte
  if (b0 == 0xF4) hi = 0x8F;           // above U+10FFFF
  const unsigned char b1 = s[i + 1];
  if (b1 < lo || b1 > hi) return 0;
  for (size_t k = 2; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return 0;
  return n;
}

// The two-character escapes as pairs (letter after the backslash, character): RFC 8259 section 7.
static constexpr char kEscapes[] = "\"\"\\\\//b\bf\fn\nr\rt\t";

static void append_utf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out += char(cp);
  } else if (cp < 0x800) {
    out += char(0xC0 | (cp >> 6));
    out += char(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += char(0xE0 | (cp >> 12));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  } else {
    out += char(0xF0 | (cp >> 18));
    out += char(0x80 | ((cp >> 12) & 0x3F));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  }
}

// ---- the parser ----

class JsonParser {
 public:
  JsonParser(std::string_view s, const std::string& what, size_t base)
      : s_(s), what_(what), base_(base) {}

  Json document() {
    skip_space();
    Json v = value(0);
    skip_space();
    if (pos_ != s_.size()) expected("the end of the input after the JSON value");
    return v;
  }

 private:
  std::string_view s_;
  const std::string& what_;
  size_t base_;
  size_t pos_ = 0;

  [[noreturn]] void error_at(size_t pos, const std::string& message) const {
    fail(what_, ": byte ", base_ + pos, ": ", message);
  }

  // "expected X, found 'c'" about the byte at pos_.
  [[noreturn]] void expected(const std::string& what) const {
    std::string found = "the end of the input";
    if (pos_ < s_.size()) {
      const unsigned char c = s_[pos_];
      char buf[16];
      if (c >= 0x20 && c < 0x7F)
        std::snprintf(buf, sizeof buf, "'%c'", c);
      else
        std::snprintf(buf, sizeof buf, "byte 0x%02x", c);
      found = buf;
    }
    error_at(pos_, "expected " + what + ", found " + found);
  }

  bool at_end() const { return pos_ >= s_.size(); }
  char peek() const { return at_end() ? '\0' : s_[pos_]; }
  bool is_digit() const { return !at_end() && s_[pos_] >= '0' && s_[pos_] <= '9'; }
  bool take(char c) {  // consumes c if it is next
    if (at_end() || s_[pos_] != c) return false;
    ++pos_;
    return true;
  }

  void skip_space() {
    while (!at_end() && (peek() == ' ' || peek() == '\t' || peek() == '\n' || peek() == '\r'))
      ++pos_;
  }

  Json value(int depth) {
    switch (peek()) {
      case '{': return object(depth + 1);
      case '[': return array(depth + 1);
      case '"': return Json::string(string_body());
      case 't': return literal("true", Json::boolean(true));
      case 'f': return literal("false", Json::boolean(false));
      case 'n': return literal("null", Json());
      default:
        if (peek() == '-' || is_digit()) return number();
        expected("a value");
    }
  }

  Json literal(std::string_view word, Json v) {
    if (s_.substr(pos_, word.size()) != word) expected(std::string("'").append(word) + "'");
    pos_ += word.size();
    return v;
  }

  void enter(int depth) const {
    if (depth > kJsonMaxDepth)
      error_at(pos_, "arrays and objects nested deeper than " + std::to_string(kJsonMaxDepth) +
                         " levels");
  }

  Json array(int depth) {
    enter(depth);
    Json v = Json::array();
    ++pos_;  // '['
    skip_space();
    if (take(']')) return v;
    for (;;) {
      v.items_.push_back(value(depth));
      skip_space();
      if (take(']')) return v;
      if (!take(',')) expected("',' or ']' in an array");
      skip_space();
    }
  }

  Json object(int depth) {
    enter(depth);
    Json v = Json::object();
    std::set<std::string> keys;  // a tree, not a hash: no worst case on hostile keys
    ++pos_;                      // '{'
    skip_space();
    if (take('}')) return v;
    for (;;) {
      if (peek() != '"') expected("a string key in an object");
      const size_t key_pos = pos_;
      std::string key = string_body();
      if (!keys.insert(key).second) error_at(key_pos, "duplicate key '" + key + "'");
      skip_space();
      if (!take(':')) expected("':' after an object key");
      skip_space();
      v.members_.emplace_back(std::move(key), value(depth));
      skip_space();
      if (take('}')) return v;
      if (!take(',')) expected("',' or '}' in an object");
      skip_space();
    }
  }

  // number = [ '-' ] ( '0' | [1-9] digit* ) [ '.' digit+ ] [ ( 'e' | 'E' ) [ '+' | '-' ] digit+ ]
  Json number() {
    const size_t start = pos_;
    take('-');
    if (!is_digit()) expected("a digit");
    if (take('0') && is_digit()) error_at(pos_ - 1, "numbers cannot have a leading zero");
    while (is_digit()) ++pos_;
    if (take('.')) {
      if (!is_digit()) expected("a digit after the decimal point");
      while (is_digit()) ++pos_;
    }
    if (take('e') || take('E')) {
      if (!take('+')) take('-');
      if (!is_digit()) expected("a digit in the exponent");
      while (is_digit()) ++pos_;
    }
    return Json(Json::Type::number, std::string(s_.substr(start, pos_ - start)));
  }

  uint32_t hex4() {
    uint32_t cp = 0;
    for (int k = 0; k < 4; ++k, ++pos_) {
      const char c = peek();
      const int d = c >= '0' && c <= '9'   ? c - '0'
                    : c >= 'a' && c <= 'f' ? c - 'a' + 10
                    : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                           : -1;
      if (d < 0) expected("4 hex digits after \\u");
      cp = cp * 16 + uint32_t(d);
    }
    return cp;
  }

  // pos_ is just past the backslash.
  void escape(std::string& out) {
    for (const char* p = kEscapes; *p; p += 2)
      if (take(p[0])) {
        out += p[1];
        return;
      }
    if (!take('u')) expected("an escape: \\\" \\\\ \\/ \\b \\f \\n \\r \\t or \\uXXXX");
    uint32_t cp = hex4();
    if (cp >= 0xDC00 && cp <= 0xDFFF) error_at(pos_ - 6, "lone low surrogate in a \\u escape");
    if (cp >= 0xD800 && cp <= 0xDBFF) {
      if (s_.substr(pos_, 2) != "\\u") expected("a low surrogate \\uDC00-\\uDFFF");
      pos_ += 2;
      const uint32_t lo = hex4();
      if (lo < 0xDC00 || lo > 0xDFFF)
        error_at(pos_ - 6, "expected a low surrogate \\uDC00-\\uDFFF");
      cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
    }
    append_utf8(out, cp);
  }

  // pos_ is at the opening quote; returns the decoded string and leaves pos_ past the closing one.
  std::string string_body() {
    std::string out;
    ++pos_;
    for (;;) {
      if (at_end()) expected("'\"' to close the string");
      const unsigned char c = s_[pos_];
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (c == '\\') {
        ++pos_;
        escape(out);
      } else if (c < 0x20) {
        expected("a character or an escape in a string (control characters must be escaped)");
      } else {
        const size_t n = utf8_sequence_length(s_, pos_);
        if (n == 0) expected("valid UTF-8");
        out.append(s_.substr(pos_, n));
        pos_ += n;
      }
    }
  }
};

Json parse_json(std::string_view text, const std::string& what, size_t base_offset) {
  return JsonParser(text, what, base_offset).document();
}

// ---- the writer ----

static void write_string(std::string& out, const std::string& s) {
  out += '"';
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = s[i];
    const char* pair = kEscapes;  // '/' may stay as it is
    while (*pair && (pair[1] != char(c) || c == '/')) pair += 2;
    if (*pair) {
      out += '\\';
      out += pair[0];
      ++i;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
      ++i;
    } else {
      const size_t n = utf8_sequence_length(s, i);
      QLOSS_CHECK(n > 0, "to_json: string is not valid UTF-8 at byte ", i);
      out.append(s, i, n);
      i += n;
    }
  }
  out += '"';
}

static void write_value(std::string& out, const Json& v, int indent, int level) {
  // Before each item: a newline and the indentation of the inner level when pretty.
  auto newline = [&](int lvl) {
    if (indent >= 0) out += '\n' + std::string(size_t(indent) * size_t(lvl), ' ');
  };
  switch (v.type()) {
    case Json::Type::null: out += "null"; break;
    case Json::Type::boolean: out += v.as_bool() ? "true" : "false"; break;
    case Json::Type::number: out += v.number_text(); break;
    case Json::Type::string: write_string(out, v.as_string()); break;
    case Json::Type::array: {
      const auto& items = v.as_array();
      out += '[';
      for (size_t i = 0; i < items.size(); ++i) {
        if (i > 0) out += ',';
        newline(level + 1);
        write_value(out, items[i], indent, level + 1);
      }
      if (!items.empty()) newline(level);
      out += ']';
      break;
    }
    case Json::Type::object: {
      const auto& members = v.as_object();
      out += '{';
      for (size_t i = 0; i < members.size(); ++i) {
        if (i > 0) out += ',';
        newline(level + 1);
        write_string(out, members[i].first);
        out += indent >= 0 ? ": " : ":";
        write_value(out, members[i].second, indent, level + 1);
      }
      if (!members.empty()) newline(level);
      out += '}';
      break;
    }
  }
}

std::string to_json(const Json& value, int indent) {
  std::string out;
  write_value(out, value, indent, 0);
  return out;
}

}  // namespace qloss
