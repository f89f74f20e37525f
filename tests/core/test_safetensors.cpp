// test_safetensors.cpp: checkpoint files: round trips, the byte layout of the spec, files as
// Python writes them, a table of malformed files with their messages, and corruption: every
// truncation and every single flipped bit of a qloss-written file must be refused.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/crc32.h"
#include "core/io/json.h"
#include "core/io/safetensors.h"
#include "tests/test_util.h"

using qloss::ArrayView;
using qloss::SafetensorsFile;

namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A file in the spec's layout around a hand-written header (no padding added).
std::string make_file(const std::string& header, const std::string& data) {
  std::string bytes(8, '\0');
  for (int k = 0; k < 8; ++k) bytes[k] = char(uint64_t(header.size()) >> (8 * k));
  return bytes + header + data;
}

// Four tensors of every kind: a matrix, int64 values beyond double precision, a scalar, empty.
struct Small {
  std::vector<float> w = {1.5f, -2.0f, 3.25f, 0.0f, 5.0f, -6.5f};
  std::vector<int64_t> idx = {-1, 9007199254740993LL};
  int64_t step = 42;
  std::vector<ArrayView> views() const {
    return {{"w", "F32", {2, 3}, w.data()},
            {"idx", "I64", {2}, idx.data()},
            {"step", "I64", {}, &step},
            {"empty", "F32", {0, 4}, nullptr}};
  }
};

std::string small_file(const std::string& name) {
  const std::string path = qloss::test::temp_dir(name) + "/small.safetensors";
  qloss::save_safetensors(path, Small().views(), {{"epoch", "3"}, {"note", "\xC3\xA9t\xC3\xA9"}});
  return path;
}

std::string error_of(const std::string& bytes) {
  try {
    qloss::parse_safetensors(bytes, "f.st");
  } catch (const qloss::Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("safetensors: crc32 gives the standard check value") {
  CHECK(qloss::crc32_update(0, "123456789", 9) == 0xCBF43926u);
  CHECK(qloss::crc32_update(qloss::crc32_update(0, "1234", 4), "56789", 5) == 0xCBF43926u);
  CHECK(qloss::crc32_update(0, "", 0) == 0u);
}

TEST_CASE("safetensors: round trip of F32, I64, a scalar and an empty tensor") {
  const std::string path = small_file("st_round_trip");
  const SafetensorsFile f = qloss::load_safetensors(path);
  const Small s;
  REQUIRE(f.arrays.size() == 4);
  const qloss::Array& w = f.arrays.at("w");
  CHECK(w.dtype == "F32");
  CHECK(w.shape == std::vector<int64_t>{2, 3});
  CHECK(w.f32 == s.w);
  CHECK(w.i64.empty());
  CHECK(f.arrays.at("idx").i64 == s.idx);
  const qloss::Array& step = f.arrays.at("step");
  CHECK(step.shape.empty());
  CHECK(step.numel() == 1);
  CHECK(step.i64 == std::vector<int64_t>{42});
  const qloss::Array& empty = f.arrays.at("empty");
  CHECK(empty.shape == std::vector<int64_t>{0, 4});
  CHECK(empty.numel() == 0);
  CHECK(empty.f32.empty());
  // The checksum keys are checked and removed; the caller's metadata comes back as given.
  CHECK(f.metadata ==
        std::map<std::string, std::string>{{"epoch", "3"}, {"note", "\xC3\xA9t\xC3\xA9"}});
  CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
  // Saving again replaces the file.
  const float one = 1.0f;
  qloss::save_safetensors(path, {{"one", "F32", {1}, &one}}, {});
  CHECK(qloss::load_safetensors(path).arrays.count("w") == 0);
}

TEST_CASE("safetensors: the bytes follow the spec") {
  const std::string bytes = read_bytes(small_file("st_layout"));
  REQUIRE(bytes.size() >= 8);
  uint64_t n = 0;
  for (int k = 0; k < 8; ++k) n |= uint64_t(uint8_t(bytes[k])) << (8 * k);
  CHECK(n % 8 == 0);
  const Small s;
  const size_t data_size = 6 * 4 + 2 * 8 + 8;
  REQUIRE(bytes.size() == 8 + n + data_size);
  const std::string header = bytes.substr(8, n);
  CHECK(header.front() == '{');
  CHECK(header.find_last_not_of(' ') + 1 > n - 8);  // at most 7 bytes of padding
  const qloss::Json h = qloss::parse_json(header, "header");
  const auto& members = h.as_object();
  REQUIRE(members.size() == 5);
  CHECK(members[0].first == "__metadata__");
  const qloss::Json& meta = members[0].second;
  CHECK(meta.at("epoch").as_string() == "3");
  CHECK(meta.at("qloss.checksum_kind").as_string() == "crc32");
  CHECK(meta.at("qloss.checksum").as_string().size() == 8);
  // Tensors in the order given, offsets relative to the data buffer.
  const char* names[] = {"w", "idx", "step", "empty"};
  const int64_t offsets[][2] = {{0, 24}, {24, 40}, {40, 48}, {48, 48}};
  for (int i = 0; i < 4; ++i) {
    CAPTURE(names[i]);
    CHECK(members[i + 1].first == names[i]);
    const auto& off = members[i + 1].second.at("data_offsets").as_array();
    CHECK(off[0].as_int64() == offsets[i][0]);
    CHECK(off[1].as_int64() == offsets[i][1]);
  }
  CHECK(to_json(members[1].second) == R"({"dtype":"F32","shape":[2,3],"data_offsets":[0,24]})");
  CHECK(to_json(members[3].second.at("shape")) == "[]");
  const char* data = bytes.data() + 8 + n;
  CHECK(std::memcmp(data, s.w.data(), 24) == 0);
  CHECK(std::memcmp(data + 24, s.idx.data(), 16) == 0);
  CHECK(uint8_t(data[40]) == 42);  // little-endian int64 42
}

TEST_CASE("safetensors: every truncation of a file is refused") {
  const std::string bytes = read_bytes(small_file("st_truncate"));
  for (size_t n = 0; n < bytes.size(); ++n) {
    CAPTURE(n);
    CHECK_THROWS_AS(qloss::parse_safetensors(std::string_view(bytes).substr(0, n), "f"),
                    qloss::Error);
  }
}

TEST_CASE("safetensors: every single flipped bit of a file is refused") {
  const std::string bytes = read_bytes(small_file("st_bit_flip"));
  CHECK_NOTHROW(qloss::parse_safetensors(bytes, "f"));
  int missed = 0;
  for (size_t i = 0; i < bytes.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      std::string flipped = bytes;
      flipped[i] = char(flipped[i] ^ (1 << bit));
      try {
        qloss::parse_safetensors(flipped, "f");
        ++missed;
        FAIL_CHECK("bit " << bit << " of byte " << i << " flipped without an error");
      } catch (const qloss::Error&) {
      }
    }
  CHECK(missed == 0);
}

TEST_CASE("safetensors: a file as Python writes it (no checksum) loads") {
  // safetensors.numpy.save_file({"b": ..., "a": ...}, metadata={"format": "np"}): header order
  // is not offset order, and this one is not padded to 8 bytes.
  const float a[2] = {1.0f, 2.0f};
  const int64_t b = -7;
  std::string data(reinterpret_cast<const char*>(&b), 8);
  data.append(reinterpret_cast<const char*>(a), 8);
  const std::string header =
      R"({"__metadata__":{"format":"np"},"a":{"dtype":"F32","shape":[2],"data_offsets":[8,16]},)"
      R"("b":{"dtype":"I64","shape":[],"data_offsets":[0,8]}})";
  const std::string path = qloss::test::temp_dir("st_python") + "/py.safetensors";
  std::ofstream(path, std::ios::binary) << make_file(header, data);
  const SafetensorsFile f = qloss::load_safetensors(path);
  CHECK(f.metadata == std::map<std::string, std::string>{{"format", "np"}});
  CHECK(f.arrays.at("a").f32 == std::vector<float>{1.0f, 2.0f});
  CHECK(f.arrays.at("b").i64 == std::vector<int64_t>{-7});
  // Without metadata, with space padding.
  const SafetensorsFile g = qloss::parse_safetensors(
      make_file(R"({"x":{"dtype":"F32","shape":[0],"data_offsets":[0,0]}}   )", ""), "g");
  CHECK(g.arrays.at("x").numel() == 0);
  CHECK(g.metadata.empty());
}

TEST_CASE("safetensors: malformed files give clear errors") {
  const auto tensor = [](const std::string& dtype, const std::string& shape,
                         const std::string& offsets) {
    return R"({"dtype":")" + dtype + R"(","shape":)" + shape + R"(,"data_offsets":)" + offsets +
           "}";
  };
  const std::string a4 = R"({"a":)" + tensor("F32", "[1]", "[0,4]");
  struct Case {
    std::string bytes, message;
  };
  std::string huge(8, '\xFF');
  const std::vector<Case> cases = {
      {"abc", "f.st: byte 0: expected the 8-byte header length, the file has only 3 bytes"},
      {make_file("{}", "").substr(0, 8) + "x",
       "f.st: byte 0: the header length 2 runs past the end"},
      {huge + "{}", "f.st: byte 0: the header length 18446744073709551615 runs past the end"},
      {make_file(R"({"a":})", ""), "f.st header: byte 13: expected a value, found '}'"},
      {make_file("[1,2]   ", ""), "f.st: byte 8: expected the header to be a JSON object"},
      {make_file("        ", ""), "f.st: byte 8: expected the header to be a JSON object"},
      {make_file("{}\n      ", ""), "f.st: byte 10: expected the header to end with '}' and only"},
      {make_file(std::string("{}\0", 3), ""), "f.st: byte 10: expected the header to end with"},
      {make_file(R"({"a":3})", ""), "f.st: tensor 'a': expected an object {dtype, shape"},
      {make_file(R"({"a":{"shape":[1],"data_offsets":[0,4]}})", std::string(4, '\0')),
       "f.st: tensor 'a': JSON: missing key 'dtype'"},
      {make_file(R"({"a":{"dtype":"F32","data_offsets":[0,4]}})", std::string(4, '\0')),
       "f.st: tensor 'a': JSON: missing key 'shape'"},
      {make_file(R"({"a":{"dtype":"F32","shape":[1]}})", std::string(4, '\0')),
       "f.st: tensor 'a': JSON: missing key 'data_offsets'"},
      {make_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4],"x":0}})", ""),
       "f.st: tensor 'a': unexpected key 'x'"},
      {make_file(R"({"a":)" + tensor("F16", "[2]", "[0,4]") + "}", std::string(4, '\0')),
       "f.st: tensor 'a': unsupported dtype 'F16' (qloss reads F32 and I64)"},
      {make_file(R"({"a":)" + tensor("F32", "[-1]", "[0,4]") + "}", ""),
       "f.st: tensor 'a': negative dimension in shape [-1]"},
      {make_file(R"({"a":)" + tensor("F32", "[1.5]", "[0,4]") + "}", ""),
       "f.st: tensor 'a': JSON: expected an integer, found 1.5"},
      {make_file(R"({"a":)" + tensor("F32", "[4294967296,4294967296]", "[0,4]") + "}", ""),
       "f.st: tensor 'a': shape [4294967296, 4294967296] has more elements than fit"},
      {make_file(R"({"a":)" + tensor("F32", "[1]", "[0]") + "}", ""),
       "f.st: tensor 'a': expected data_offsets [begin, end], found 1 numbers"},
      {make_file(R"({"a":)" + tensor("F32", "[1]", "[4,0]") + "}", std::string(4, '\0')),
       "f.st: tensor 'a': data_offsets [4, 0] do not satisfy 0 <= begin <= end"},
      {make_file(R"({"a":)" + tensor("F32", "[1]", "[4,8]") + "}", std::string(4, '\0')),
       "f.st: tensor 'a': data_offsets [4, 8] end past the data buffer of 4 bytes"},
      {make_file(R"({"a":)" + tensor("F32", "[2]", "[0,4]") + "}", std::string(4, '\0')),
       "f.st: tensor 'a': data_offsets [0, 4] hold 4 bytes but shape [2] of F32 needs 8"},
      {make_file(a4 + R"(,"b":)" + tensor("F32", "[1]", "[0,4]") + "}", std::string(4, '\0')),
       "f.st: tensor 'b' starts at data byte 0 inside tensor 'a' (which ends at 4): tensors must "
       "not overlap"},
      {make_file(a4 + R"(,"b":)" + tensor("F32", "[1]", "[8,12]") + "}", std::string(12, '\0')),
       "f.st: data bytes [4, 8) belong to no tensor"},
      {make_file(a4 + "}", std::string(8, '\0')), "f.st: data bytes [4, 8) belong to no tensor"},
      {make_file(a4 + R"(,"a":)" + tensor("F32", "[1]", "[4,8]") + "}", std::string(8, '\0')),
       "f.st header: byte 62: duplicate key 'a'"},
      {make_file(R"({"__metadata__":{"k":1}})", ""),
       "f.st: __metadata__: the value of 'k' must be a string, found a number"},
      {make_file(R"({"__metadata__":[]})", ""),
       "f.st: __metadata__: JSON: expected an object, found an array"},
      {make_file(R"({"__metadata__":{"qloss.checksum":"00000000"}})", ""),
       "f.st: checksum missing: the metadata has only one of qloss.checksum and"},
      {make_file(R"({"__metadata__":{"qloss.checksum":"0","qloss.checksum_kind":"md5"}})", ""),
       "f.st: unsupported qloss.checksum_kind 'md5' (qloss knows crc32)"},
      {make_file(R"({"__metadata__":{"qloss.checksum":"00000000","qloss.checksum_kind":"crc32"}})",
                 ""),
       "f.st: checksum mismatch: the file is corrupt"},
  };
  for (const Case& c : cases) {
    const std::string message = error_of(c.bytes);
    CHECK_MESSAGE(message.rfind(c.message, 0) == 0, "expected: ", c.message, "\ngot: ", message);
  }
}

TEST_CASE("safetensors: file errors name the path") {
  const std::string dir = qloss::test::temp_dir("st_paths");
  const std::string missing = dir + "/missing.safetensors";
  CHECK_THROWS_WITH_AS(qloss::load_safetensors(missing),
                       doctest::Contains(("cannot open '" + missing + "'").c_str()), qloss::Error);
  const std::string unwritable = dir + "/no/such/folder/x.safetensors";
  CHECK_THROWS_WITH_AS(qloss::save_safetensors(unwritable, {}, {}),
                       doctest::Contains(("cannot write '" + unwritable + "'").c_str()),
                       qloss::Error);
  std::ofstream(dir + "/short.safetensors") << "abc";
  CHECK_THROWS_WITH_AS(qloss::load_safetensors(dir + "/short.safetensors"),
                       doctest::Contains((dir + "/short.safetensors: byte 0:").c_str()),
                       qloss::Error);
}

TEST_CASE("safetensors: save refuses what it cannot write") {
  const std::string path = qloss::test::temp_dir("st_save_errors") + "/x.safetensors";
  const float x[2] = {1.0f, 2.0f};
  const auto error_of_save = [&](const std::vector<ArrayView>& arrays,
                                 const std::map<std::string, std::string>& metadata) {
    try {
      qloss::save_safetensors(path, arrays, metadata);
    } catch (const qloss::Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK(error_of_save({{"x", "F16", {2}, x}}, {}) ==
        path + ": tensor 'x': unsupported dtype 'F16' (qloss writes F32, I64)");
  CHECK(error_of_save({{"x", "F32", {-2}, x}}, {}) ==
        path + ": tensor 'x': negative dimension in shape [-2]");
  CHECK(error_of_save({{"x", "F32", {2}, nullptr}}, {}) ==
        path + ": tensor 'x': no data for 8 bytes");
  CHECK(error_of_save({{"__metadata__", "F32", {2}, x}}, {}) ==
        path + ": tensor '__metadata__': the name is reserved");
  CHECK(error_of_save({{"x", "F32", {2}, x}, {"x", "F32", {1}, x}}, {}) ==
        path + ": tensor 'x' is given twice");
  CHECK(error_of_save({}, {{"qloss.checksum", "0"}}) ==
        path + ": metadata key 'qloss.checksum' is reserved");
  CHECK_FALSE(std::filesystem::exists(path));
  CHECK(error_of_save({}, {}) == "(no error)");  // a file with no tensors is valid
  CHECK(qloss::load_safetensors(path).arrays.empty());
}
