// json.h: a small strict JSON value, its parser and its writer (RFC 8259).
//
// Used for the safetensors header and for config files. A Json is one of null, bool, number,
// string, array or object. Objects keep their members in insertion order and never hold a key
// twice. Numbers keep their text, so a 64-bit integer survives a round trip exactly
// (9007199254740993 is not a double) and as_int64() refuses 1.5 or 1e3 instead of rounding.
//
// The parser is written for hostile input: it never recurses deeper than kJsonMaxDepth, runs in
// time linear in the input, and reports every failure as a qloss::Error with the byte offset.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace qloss {

inline constexpr int kJsonMaxDepth = 64;  // arrays and objects nested deeper are refused

struct Json {
  enum class Type { null, boolean, number, string, array, object };

  Json() = default;  // null
  static Json boolean(bool b);
  static Json integer(int64_t v);
  static Json number(double v);  // finite only: JSON has no nan or inf
  static Json string(std::string s);
  static Json array();
  static Json object();

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::null; }
  bool is_bool() const { return type_ == Type::boolean; }
  bool is_number() const { return type_ == Type::number; }
  bool is_string() const { return type_ == Type::string; }
  bool is_array() const { return type_ == Type::array; }
  bool is_object() const { return type_ == Type::object; }

  // Typed access; each throws qloss::Error "expected <type>, found <type>" on a mismatch.
  bool as_bool() const;
  int64_t as_int64() const;  // integer text only, within int64 range
  double as_double() const;  // any number, nearest double
  const std::string& as_string() const;
  const std::vector<Json>& as_array() const;
  const std::vector<std::pair<std::string, Json>>& as_object() const;
  const std::string& number_text() const;  // the number exactly as written

  const Json* find(const std::string& key) const;  // the member's value, or null if absent
  const Json& at(const std::string& key) const;    // throws "missing key 'key'"

  // Builders: set() replaces an existing key in place or appends a new one.
  Json& set(const std::string& key, Json value);
  Json& push_back(Json value);

 private:
  Type type_ = Type::null;
  bool bool_ = false;
  std::string text_;  // string value, or number text
  std::vector<Json> items_;
  std::vector<std::pair<std::string, Json>> members_;

  explicit Json(Type t, std::string text = {}) : type_(t), text_(std::move(text)) {}
  void expect(Type t) const;
  friend class JsonParser;
};

const char* json_type_name(Json::Type t);  // "null", "a bool", "a number", ...

// Parses one JSON document. `what` names the source in errors ("model.safetensors header");
// base_offset is added to every reported byte offset, for a document embedded in a larger file.
Json parse_json(std::string_view text, const std::string& what, size_t base_offset = 0);

// Compact JSON when indent < 0, else one member per line indented by `indent` spaces per level.
// Strings must be valid UTF-8; non-ASCII characters are written as they are.
std::string to_json(const Json& value, int indent = -1);

}  // namespace qloss
