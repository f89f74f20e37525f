// test_json.cpp: the JSON parser and writer: round trips, exact integers, escapes and unicode,
// a table of malformed documents with the message each must give, and hostile nesting.
#include <doctest/doctest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/json.h"
#include "core/rng.h"

using qloss::Json;
using qloss::parse_json;
using qloss::to_json;

TEST_CASE("json: compact and pretty round trip") {
  const std::string text =
      R"({"a":[1,-2.5,1e+300,true,false,null],"b":{"c":"d","e":{},"f":[]},"z":0})";
  const Json v = parse_json(text, "doc");
  CHECK(to_json(v) == text);
  const std::string pretty = to_json(v, 2);
  CHECK(to_json(parse_json(pretty, "pretty")) == text);
  CHECK(to_json(parse_json(R"( {"k" : [ 1 , {"x":null} ] } )", "doc"), 2) ==
        "{\n  \"k\": [\n    1,\n    {\n      \"x\": null\n    }\n  ]\n}");
  // Insertion order is kept, not sorted.
  CHECK(to_json(parse_json(R"({"b":1,"a":2})", "doc")) == R"({"b":1,"a":2})");
}

TEST_CASE("json: builders and typed accessors") {
  Json v = Json::object();
  v.set("n", Json::integer(3)).set("x", Json::number(0.1)).set("s", Json::string("hi"));
  Json list = Json::array();
  list.push_back(Json::boolean(true)).push_back(Json());
  v.set("list", list).set("n", Json::integer(-4));  // replaces in place
  CHECK(to_json(v) == R"({"n":-4,"x":0.1,"s":"hi","list":[true,null]})");
  CHECK(v.at("n").as_int64() == -4);
  CHECK(v.at("x").as_double() == 0.1);
  CHECK(v.at("s").as_string() == "hi");
  CHECK(v.at("list").as_array()[0].as_bool());
  CHECK(v.at("list").as_array()[1].is_null());
  CHECK(v.find("nope") == nullptr);
  CHECK_THROWS_WITH_AS(v.at("nope"), "JSON: missing key 'nope'", qloss::Error);
  CHECK_THROWS_WITH_AS(v.at("s").as_int64(), "JSON: expected a number, found a string",
                       qloss::Error);
  CHECK_THROWS_WITH_AS(v.at("n").as_object(), "JSON: expected an object, found a number",
                       qloss::Error);
  CHECK_THROWS_WITH_AS(v.push_back(Json()), "JSON: expected an array, found an object",
                       qloss::Error);
  CHECK_THROWS_AS(Json::number(NAN), qloss::Error);
  CHECK_THROWS_AS(Json::number(INFINITY), qloss::Error);
}

TEST_CASE("json: doubles round trip bit for bit") {
  const double values[] = {0.1,     1.0 / 3.0, -2.5,        1e-300, 5e-324,
                           DBL_MAX, -DBL_MIN,  123456789.0, 0.0,    6.02214076e23};
  for (double x : values) {
    const std::string text = to_json(Json::number(x));
    const double back = parse_json(text, "doc").as_double();
    CHECK_MESSAGE(std::memcmp(&back, &x, sizeof x) == 0, text);
  }
  CHECK(to_json(Json::number(2.0)) == "2");
  CHECK(parse_json("-1.25E+2", "doc").as_double() == -125.0);
  CHECK_THROWS_WITH_AS(parse_json("1e400", "doc").as_double(),
                       "JSON: number 1e400 is out of the double range", qloss::Error);
}

TEST_CASE("json: integers are exact in int64") {
  CHECK(parse_json("9007199254740993", "doc").as_int64() == 9007199254740993LL);  // 2^53 + 1
  CHECK(to_json(parse_json("9007199254740993", "doc")) == "9007199254740993");
  CHECK(parse_json("9223372036854775807", "doc").as_int64() == INT64_MAX);
  CHECK(parse_json("-9223372036854775808", "doc").as_int64() == INT64_MIN);
  CHECK(parse_json("-0", "doc").as_int64() == 0);
  CHECK(to_json(Json::integer(INT64_MIN)) == "-9223372036854775808");
  CHECK(parse_json("9007199254740993", "doc").as_double() == 9007199254740992.0);
  CHECK_THROWS_WITH_AS(parse_json("9223372036854775808", "doc").as_int64(),
                       "JSON: integer 9223372036854775808 is out of the int64 range", qloss::Error);
  CHECK_THROWS_WITH_AS(parse_json("1.5", "doc").as_int64(), "JSON: expected an integer, found 1.5",
                       qloss::Error);
  CHECK_THROWS_WITH_AS(parse_json("1e3", "doc").as_int64(), "JSON: expected an integer, found 1e3",
                       qloss::Error);
}

TEST_CASE("json: escapes and unicode") {
  const Json v = parse_json(R"("q\"b\\s\/b\bf\fn\nr\rt\tA\u0041e\u00e9E\u20acS\ud83d\ude00")", "d");
  CHECK(v.as_string() ==
        "q\"b\\s/b\bf\fn\nr\rt\tAAe\xC3\xA9"
        "E\xE2\x82\xAC"
        "S\xF0\x9F\x98\x80");
  CHECK(parse_json("\"\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80\"", "d").as_string() ==
        "\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80");  // raw UTF-8 passes through
  const Json nul = parse_json(R"("\u0000")", "d");
  CHECK(nul.as_string() == std::string(1, '\0'));
  CHECK(to_json(nul) == R"("\u0000")");
  CHECK(to_json(Json::string("\x01\n\"\\\x7F")) == "\"\\u0001\\n\\\"\\\\\x7F\"");
  CHECK(to_json(Json::string("\xF0\x9F\x98\x80")) == "\"\xF0\x9F\x98\x80\"");
  CHECK_THROWS_WITH_AS(to_json(Json::string("ok\xFF")),
                       "to_json: string is not valid UTF-8 at byte 2", qloss::Error);
}

TEST_CASE("json: malformed documents name the byte and what was expected") {
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"", "doc: byte 0: expected a value, found the end of the input"},
      {"[1,2,]", "doc: byte 5: expected a value, found ']'"},
      {R"({"a":1,})", "doc: byte 7: expected a string key in an object, found '}'"},
      {R"({"a" 1})", "doc: byte 5: expected ':' after an object key, found '1'"},
      {"[1 2]", "doc: byte 3: expected ',' or ']' in an array, found '2'"},
      {"[1,2", "doc: byte 4: expected ',' or ']' in an array, found the end of the input"},
      {R"({"a":1)", "doc: byte 6: expected ',' or '}' in an object, found the end of the input"},
      {"01", "doc: byte 0: numbers cannot have a leading zero"},
      {"1.", "doc: byte 2: expected a digit after the decimal point, found the end of the input"},
      {"1e+", "doc: byte 3: expected a digit in the exponent"},
      {"-x", "doc: byte 1: expected a digit, found 'x'"},
      {"+1", "doc: byte 0: expected a value, found '+'"},
      {"NaN", "doc: byte 0: expected a value, found 'N'"},
      {"tru", "doc: byte 0: expected 'true', found 't'"},
      {"// comment\n1", "doc: byte 0: expected a value, found '/'"},
      {"[1] x", "doc: byte 4: expected the end of the input after the JSON value, found 'x'"},
      {" \x01", "doc: byte 1: expected a value, found byte 0x01"},
      {"\"abc", "doc: byte 4: expected '\"' to close the string, found the end of the input"},
      {"\"a\nb\"", "doc: byte 2: expected a character or an escape in a string"},
      {R"("\x")", "doc: byte 2: expected an escape: "},
      {R"("\u12g4")", "doc: byte 5: expected 4 hex digits after \\u, found 'g'"},
      {R"("\u00")", "doc: byte 5: expected 4 hex digits after \\u, found '\"'"},
      {R"("\ud800")", "doc: byte 7: expected a low surrogate \\uDC00-\\uDFFF, found '\"'"},
      {R"("\ud800\u0041")", "doc: byte 7: expected a low surrogate \\uDC00-\\uDFFF"},
      {R"("\udc00")", "doc: byte 1: lone low surrogate in a \\u escape"},
      {"\"\xC3\x28\"", "doc: byte 1: expected valid UTF-8, found byte 0xc3"},
      {"\"\xC0\xAF\"", "doc: byte 1: expected valid UTF-8"},          // overlong '/'
      {"\"\xED\xA0\x80\"", "doc: byte 1: expected valid UTF-8"},      // encoded surrogate
      {"\"\xF4\x90\x80\x80\"", "doc: byte 1: expected valid UTF-8"},  // above U+10FFFF
      {"\"ab\xE2\x82\"", "doc: byte 3: expected valid UTF-8"},        // truncated sequence
      {R"({"a":1,"a":2})", "doc: byte 7: duplicate key 'a'"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.text);
    std::string message;
    try {
      parse_json(c.text, "doc");
    } catch (const qloss::Error& e) {
      message = e.what();
    }
    CHECK_MESSAGE(message.rfind(c.message, 0) == 0, "got: ", message);
  }
  CHECK_THROWS_WITH_AS(parse_json("[1,]", "hdr", 8), "hdr: byte 11: expected a value, found ']'",
                       qloss::Error);
}

TEST_CASE("json: deep nesting is refused, not a stack overflow") {
  const auto nested = [](size_t depth) {
    return std::string(depth, '[') + std::string(depth, ']');
  };
  CHECK_NOTHROW(parse_json(nested(qloss::kJsonMaxDepth), "doc"));
  CHECK_THROWS_WITH_AS(parse_json(nested(qloss::kJsonMaxDepth + 1), "doc"),
                       "doc: byte 64: arrays and objects nested deeper than 64 levels",
                       qloss::Error);
  CHECK_THROWS_AS(parse_json(std::string(1000000, '['), "doc"), qloss::Error);
  std::string objects;
  for (int i = 0; i < 100; ++i) objects += "{\"a\":";
  CHECK_THROWS_AS(parse_json(objects, "doc"), qloss::Error);
}

TEST_CASE("json: mutated and truncated documents parse or throw, never crash") {
  const std::string text =
      R"({"k":[1,-2.5e-3,"\u00e9\ud83d\ude00 x",{"n":null,"t":true}],"\u20ac":"é"})";
  for (size_t n = 0; n < text.size(); ++n) {
    try {
      parse_json(text.substr(0, n), "doc");
    } catch (const qloss::Error&) {
    }
  }
  qloss::Rng rng(7, 0);
  int parsed = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::string s = text;
    for (int edits = 1 + int(rng.below(3)); edits > 0; --edits)
      s[rng.below(uint32_t(s.size()))] = char(rng.below(256));
    try {
      const Json v = parse_json(s, "doc");
      CHECK(to_json(parse_json(to_json(v), "again")) == to_json(v));
      ++parsed;
    } catch (const qloss::Error&) {
    }
  }
  CHECK(parsed > 0);
}
